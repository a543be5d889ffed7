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
// It runs after both models' end-of-step rates and before the next neighbour update, and
// touches only the ports: the models' stages of one phase still run side by side.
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

  /// The stage body: stations and volumes for every interface.
  void exchange();
  /// The coupler's node: reads both models' state after the step, writes their ports.
  StageSpec stage();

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
