#pragma once
// A line's immutable finite-element model: nodes numbered from the anchor (node 0) to the top
// (node n-1), two-node truss elements between consecutive nodes. Properties are premultiplied per
// element so kernels do no unit bookkeeping. The changing numbers live in LineState.
#include <string>
#include <vector>

#include "engine/core/types.h"

namespace fps::engine {

// Per-element constants. Hydrodynamic loads are per unit UNSTRETCHED length (the displaced volume and
// the drag area of a stretched rope do not grow with strain, to first order), so every coefficient
// below is already multiplied by L0.
struct ElementProps {
  double L0 = 0.0;          // unstretched length [m]
  double EA = 0.0;          // axial stiffness [N]
  double c_axial = 0.0;     // axial damping [N s]: N = EA eps + c_axial deps/dt
  double mass = 0.0;        // structural mass [kg] = m' L0
  double wet_weight = 0.0;  // weight in water [N] = (m' - rho A_b) g L0 (negative: buoyant)
  double drag_n = 0.0;      // 1/2 rho Cdn D L0 [kg/m]: f_n = drag_n |u_rn| u_rn
  double drag_t = 0.0;      // 1/2 rho Cdt pi D L0 [kg/m]: f_t = drag_t |u_rt| u_rt
  double added_n = 0.0;     // rho Can A_b L0 [kg]
  double added_t = 0.0;     // rho Cat A_b L0 [kg]
  double displaced = 0.0;   // rho A_b L0 [kg]: Froude-Krylov inertia
  double contact = 0.0;     // D L0 [m^2]: seabed contact area (hydrodynamic diameter as width)
  bool compression = false; // false: a cable, N >= 0
};

struct SeabedModel {
  bool enabled = true;
  double z_m = -100.0;               // seabed level (flat)
  double stiffness_Pa_per_m = 3e6;   // see SeabedSpec
  double damping_Pa_s_per_m = 3e5;
  double friction_coefficient = 0.0;
  double friction_velocity_m_s = 0.01;
  // Touchdown smoothing (truss_element.h, EvaluateSeabedNode): the normal force (spring and damper)
  // blends in over a penetration band of this fraction of each node's resting penetration
  // p_w = w_node / (k contact) (2.9 mm for the 84 mm chain on the default seabed). At <= 1 a resting
  // node sits at or beyond the band, where the law is the sharp linear one, so grounded statics is
  // unchanged; 0 restores the sharp law (damping force discontinuous at touchdown). Range [0, ~10].
  double smoothing_fraction = 1.0;
};

struct LineModel {
  std::string name;
  std::vector<ElementProps> elements;  // elements[e] joins nodes e and e+1
  std::vector<double> s0_m;            // unstretched arclength of each node from the anchor
  std::vector<double> node_contact_m2; // seabed contact area per node: sum of half the adjacent D L0
  std::vector<double> node_weight_N;   // wet weight lumped at each node (for reference norms)
  std::vector<int> node_segment;       // segment index of each node's lower element (top: last)
  Vec3 anchor = Vec3::Zero();
  SeabedModel seabed;
  double gravity_m_s2 = 9.81;
  // Wave kinematics at the nodes on a time grid of this interval [s] (KinematicsTimeGrid;
  // environment.waves.kinematics_interval_s); 0 = summed every step (LineSolver::UpdateFluid).
  double kinematics_interval_s = 0.0;
  // Longest per-node interval of the depth-adaptive grid [s] (environment.waves.
  // kinematics_interval_max_s, a power-of-two multiple of the interval); <= the interval: uniform.
  double kinematics_interval_max_s = 0.0;

  int num_nodes() const { return static_cast<int>(s0_m.size()); }
  int num_elements() const { return static_cast<int>(elements.size()); }
  double total_length_m() const { return s0_m.empty() ? 0.0 : s0_m.back(); }
};

}  // namespace fps::engine
