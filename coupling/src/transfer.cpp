#include "swirl/coupling/transfer.hpp"

#include <algorithm>
#include <stdexcept>

namespace swirl::coupling {

WingTransfer::WingTransfer(const std::vector<Vec3>& X, const std::vector<NodeFrame>& nodes) {
  if (nodes.size() < 2) throw std::logic_error("transfer: the beam needs at least 2 nodes");
  for (std::size_t k = 1; k < nodes.size(); ++k)
    if (!(nodes[k].p.y() > nodes[k - 1].p.y())) throw std::logic_error("transfer: beam nodes must increase in y");
  for (const auto& n : nodes) R0_.push_back(n.R);
  const double y0 = nodes.front().p.y(), y1 = nodes.back().p.y();
  for (const Vec3& Xa : X) {
    const double y = std::clamp(Xa.y(), y0, y1);
    std::size_t k = 0;
    while (k + 2 < nodes.size() && nodes[k + 1].p.y() < y) ++k;
    Link l;
    l.k = static_cast<int>(k);
    l.t = (y - nodes[k].p.y()) / (nodes[k + 1].p.y() - nodes[k].p.y());
    l.d0 = nodes[k].R.transpose() * (Xa - nodes[k].p);
    l.d1 = nodes[k + 1].R.transpose() * (Xa - nodes[k + 1].p);
    links_.push_back(l);
  }
}

void WingTransfer::motion(const std::vector<NodeFrame>& n, std::vector<Vec3>& x, std::vector<Vec3>& v) const {
  x.resize(links_.size());
  v.resize(links_.size());
  for (std::size_t a = 0; a < links_.size(); ++a) {
    const Link& l = links_[a];
    const NodeFrame &A = n[l.k], &B = n[l.k + 1];
    const Vec3 r0 = A.R * l.d0, r1 = B.R * l.d1;
    x[a] = (1 - l.t) * (A.p + r0) + l.t * (B.p + r1);
    v[a] = (1 - l.t) * (A.v + A.w.cross(r0)) + l.t * (B.v + B.w.cross(r1));
  }
}

void WingTransfer::loads(const std::vector<NodeFrame>& n, const std::vector<Vec3>& F, const std::vector<Vec3>& C,
                         std::vector<Vec3>& Fn, std::vector<Vec3>& Mn) const {
  Fn.assign(n.size(), Vec3::Zero());
  Mn.assign(n.size(), Vec3::Zero());
  for (std::size_t a = 0; a < links_.size(); ++a) {
    const Link& l = links_[a];
    const Vec3 r0 = n[l.k].R * l.d0, r1 = n[l.k + 1].R * l.d1;
    Fn[l.k] += (1 - l.t) * F[a];
    Mn[l.k] += (1 - l.t) * (r0.cross(F[a]) + C[a]);
    Fn[l.k + 1] += l.t * F[a];
    Mn[l.k + 1] += l.t * (r1.cross(F[a]) + C[a]);
  }
}

Vec3 WingTransfer::point_rate(const std::vector<NodeFrame>& n, std::size_t a) const {
  const Link& l = links_[a];
  return (1 - l.t) * n[l.k].w + l.t * n[l.k + 1].w;
}

}  // namespace swirl::coupling
