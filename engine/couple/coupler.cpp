#include "sphswe/couple/coupler.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sphswe::couple {

Coupler::Coupler(std::vector<InterfaceLink> links) {
  for (InterfaceLink& setup : links) {
    Link link;
    link.a = setup.model_a ? setup.model_a->interface_port(setup.boundary_a) : nullptr;
    link.b = setup.model_b ? setup.model_b->interface_port(setup.boundary_b) : nullptr;
    if (!link.a || !link.b) throw std::logic_error("coupler: interface '" + setup.name + "' has no port on one side");
    link.setup = std::move(setup);
    links_.push_back(std::move(link));
  }
}

void Coupler::hand_over(Port& to, const sim::Model& from_model, const std::string& from_boundary) {
  // Stations a spacing apart over the buffer and one spacing more (the buffer's particles move
  // within a step; the samples are kernel sums over 1.3 spacings, linear between stations is
  // finer than they resolve); before the first neighbour update the depth is not known yet.
  const real spacing = to.spacing > 0 ? to.spacing : real(1);
  const real depth = (to.buffer_depth > 0 ? to.buffer_depth : 6 * spacing) + spacing;
  const auto count = static_cast<std::size_t>(std::ceil(depth / spacing)) + 1;
  to.beyond.resize(count);
  for (std::size_t k = 0; k < count; ++k) to.beyond[k] = spacing * static_cast<real>(k);
  // Beyond this side's line is inside the other's; the other's outward velocity is inward here.
  to.stations = from_model.sample_inside(from_boundary, to.beyond);
  for (PortState& s : to.stations) s.outward_velocity = -s.outward_velocity;
}

void Coupler::exchange() {
  for (Link& link : links_) {
    // Mass first: what each side has given (cumulative, counted at its line) the other has
    // received, the same numbers, so the two exchanges cancel exactly.
    link.b->received = link.a->given;
    link.a->received = link.b->given;
    link.a->reserve = link.b->lump;
    link.b->reserve = link.a->lump;
    link.a->other_in_transit = link.b->in_transit;
    link.b->other_in_transit = link.a->in_transit;
    link.a->other_momentum_head = link.b->momentum_head;
    link.b->other_momentum_head = link.a->momentum_head;
  }
  // The samples only read the models: every side of every interface at once.
  tbb::parallel_for(std::size_t{0}, 2 * links_.size(), [this](std::size_t k) {
    Link& link = links_[k / 2];
    if (k % 2 == 0) hand_over(*link.a, *link.setup.model_b, link.setup.boundary_b);
    else hand_over(*link.b, *link.setup.model_a, link.setup.boundary_a);
  });
}

StageSpec Coupler::stage(const std::string& name, const sim::StepContext& context, real fraction) {
  std::vector<sim::Model*> models;
  for (const Link& link : links_)
    for (sim::Model* m : {link.setup.model_a, link.setup.model_b})
      if (std::find(models.begin(), models.end(), m) == models.end()) models.push_back(m);
  // It writes the interface buffers' state (and their derived state): a model's rates follow it.
  std::vector<std::string> reads{"step"}, writes;
  for (const sim::Model* m : models) {
    for (const char* field : {".state", ".derived", ".order"}) reads.push_back(m->key() + field);
    for (const char* field : {".state", ".derived", ".ports"}) writes.push_back(m->key() + field);
  }
  const sim::StepContext* step = &context;
  return {name, std::move(reads), std::move(writes), [this, models, step, fraction] {
            exchange();
            // Each model's buffers from its own ports: the models side by side.
            tbb::parallel_for(std::size_t{0}, models.size(), [&](std::size_t k) {
              models[k]->refresh_interface_buffers(step->time + fraction * step->dt);
            });
          }};
}

}  // namespace sphswe::couple
