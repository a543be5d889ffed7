#pragma once
// The 1D-2D coupler: one node of the step's stage graph that joins models at interfaces
// (MODEL.md section 4; Chang, Sheu & Chang 2018, after Narayanaswamy et al. 2010).
//
// An interface joins two open boundaries of kind `interface` (couple/port.hpp): a reach end
// and a straight 2D edge across the channel, the reach's section matched to the edge. Beyond
// each line the boundary's buffer overlaps the other model's water; once per step the coupler
//   * samples each model at the stations its partner's buffer spans (the 1D section state at
//     chainages inside the reach; the 2D depth and discharge integrated across the edge at
//     distances inside the region) and hands them over, so each buffer carries the other
//     model's area, level and velocity where it sits (discharge passes downstream and level
//     upstream, in whichever direction the water flows; a 2D side that gives keeps its own
//     spread of velocity across the edge and takes the mean and the level only);
//   * passes the volume each side gave (water that crossed its line) to the other side, whose
//     buffer lets exactly that volume in. Exchange is counted once on each side and cancels.
// It runs twice a step, between both models' derive and rates phases (after predict and after
// correct): each buffer then carries the other model's state of the same moment, not of the
// step's start. Lagging by a step, as when the coupler ran once after the step, the buffers
// sent back a wave that shrank with the step (cases/coupled_dambreak/README.md). It touches
// only the ports and the interface buffers: the models' stages of one phase still run side by
// side.
#include <memory>
#include <string>
#include <vector>

#include "sphswe/couple/port.hpp"
#include "sphswe/sched/stage_graph.hpp"
#include "sphswe/sim/model.hpp"

namespace sphswe::couple {

/// One interface: the boundary names on its two sides and the models that hold them.
struct InterfaceLink {
  std::string name;
  sim::Model* model_a = nullptr;  ///< the reach's model (1D)
  std::string boundary_a;
  sim::Model* model_b = nullptr;  ///< the region's model (2D)
  std::string boundary_b;
};

class Coupler {
 public:
  /// Throws std::logic_error if a named port does not exist (the driver checks the input).
  explicit Coupler(std::vector<InterfaceLink> links);

  /// Volumes and stations for every interface.
  void exchange();
  /// A coupler node, run `fraction` of the step in (1/2 after predict, 1 after correct): the
  /// exchange, then every interface buffer takes its stations (Model::refresh_interface_buffers).
  StageSpec stage(const std::string& name, const sim::StepContext& context, real fraction);

 private:
  struct Link {
    InterfaceLink setup;
    Port *a = nullptr, *b = nullptr;
  };
  /// Fills `to`'s stations from `from_model` sampled inside its boundary `from_boundary`.
  static void hand_over(Port& to, const sim::Model& from_model, const std::string& from_boundary);
  std::vector<Link> links_;
};

}  // namespace sphswe::couple
