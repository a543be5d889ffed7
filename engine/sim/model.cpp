#include "sphswe/sim/model.hpp"

#include <stdexcept>

namespace sphswe::sim {

StageSpec model_stage(const std::string& key, StepPhase phase, const StepContext& context, const StepBodies& bodies) {
  auto f = [&key](const char* field) { return key + "." + field; };
  const StepContext* ctx = &context;
  auto run = [ctx](const std::function<void(const StepContext&)>& fn) -> std::function<void()> {
    return [fn, ctx] { fn(*ctx); };
  };
  std::function<void()> body = run(phase == StepPhase::neighbours ? bodies.neighbours
                                   : phase == StepPhase::predict  ? bodies.predict
                                   : phase == StepPhase::correct  ? bodies.correct
                                   : phase == StepPhase::derive_mid || phase == StepPhase::derive_end ? bodies.derive
                                                                  : bodies.rates);
  switch (phase) {
    case StepPhase::neighbours:
      return {f("neighbours"), {f("state"), f("ports"), "step"}, {f("order"), f("state"), f("state0"), f("rates"), f("derived")},
              std::move(body)};
    case StepPhase::predict:
      return {f("predict"), {f("rates"), f("order"), "step"}, {f("state"), f("state0")}, std::move(body)};
    case StepPhase::derive_mid:
      return {f("derive_mid"), {f("state"), f("order")}, {f("derived")}, std::move(body)};
    case StepPhase::rates_mid:
      return {f("rates_mid"), {f("state"), f("derived"), f("order")}, {f("rates"), f("derived")}, std::move(body)};
    case StepPhase::correct:
      return {f("correct"), {f("rates"), f("state0"), "step"}, {f("state")}, std::move(body)};
    case StepPhase::derive_end:
      return {f("derive_end"), {f("state"), f("order")}, {f("derived")}, std::move(body)};
    case StepPhase::rates_end:
      return {f("rates_end"), {f("state"), f("derived"), f("order")}, {f("rates"), f("derived")}, std::move(body)};
  }
  throw std::logic_error("model_stage: unknown phase");
}

void run_step(Model& model, real time, real dt) {
  const StepContext context{time, dt};
  for (StepPhase phase : step_phases) model.stage(phase, context).body();
}

}  // namespace sphswe::sim
