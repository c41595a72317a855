#pragma once
// Transfer between the aerodynamic surface and the wing beam.
//
// Each aerodynamic point a, at undeformed position X_a with span station y_a, is linked to the
// two beam nodes k, k+1 around it (y_k <= y_a <= y_k+1, t = (y_a - y_k) / (y_k+1 - y_k)) as a
// blend of the two nodes' rigid motions:
//   x_a = (1 - t) (p_k + r_ka) + t (p_k+1 + r_k+1,a),   r_ka = R_k R0_k^T (X_a - P_k)
//   v_a = (1 - t) (v_k + w_k x r_ka) + t (v_k+1 + w_k+1 x r_k+1,a)
// with p, R, v, w the node frames now and P, R0 at rest. Loads are moved with the transpose of
// the same map: a force F_a and couple C_a at point a give node k
//   F_k += (1 - t) F_a,   M_k += (1 - t) (r_ka x F_a + C_a)     (about the node's position p_k)
// and node k+1 likewise with t. Then, exactly:
//   sum_k F_k.v_k + M_k.w_k = sum_a F_a.v_a + C_a.((1 - t) w_k + t w_k+1)   (power)
//   sum_k F_k = sum_a F_a,  sum_k (M_k + p_k x F_k) = sum_a (C_a + x_a x F_a)  (resultants)
#include <Eigen/Dense>

#include <vector>

namespace swirl::coupling {

using Vec3 = Eigen::Vector3d;

/// A beam node's frame in G.
struct NodeFrame {
  Vec3 p = Vec3::Zero(), v = Vec3::Zero(), w = Vec3::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
};

class WingTransfer {
public:
  /// X: aerodynamic points at rest; nodes: the beam nodes at rest, y increasing from the root.
  WingTransfer(const std::vector<Vec3>& X, const std::vector<NodeFrame>& nodes);

  std::size_t points() const { return links_.size(); }

  void motion(const std::vector<NodeFrame>& nodes, std::vector<Vec3>& x, std::vector<Vec3>& v) const;

  /// Node loads (force, and moment about the node's current position) from point forces and
  /// couples; F and C per point.
  void loads(const std::vector<NodeFrame>& nodes, const std::vector<Vec3>& F, const std::vector<Vec3>& C,
             std::vector<Vec3>& F_node, std::vector<Vec3>& M_node) const;

  /// Angular velocity the transfer assigns to point a (for the power balance).
  Vec3 point_rate(const std::vector<NodeFrame>& nodes, std::size_t a) const;

private:
  struct Link {
    int k = 0;
    double t = 0;
    Vec3 d0, d1;  // X_a - P_k and X_a - P_k+1, rotated back to the nodes' rest frames
  };
  std::vector<Link> links_;
  std::vector<Eigen::Matrix3d> R0_;
};

}  // namespace swirl::coupling
