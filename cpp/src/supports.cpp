// Rigid supports (feet on the floor, a hand on a rail): their rows, the support-consistent
// projection and the set-up checks (supports.hpp, docs/design/floating_base.md).
#include "multicontact/supports.hpp"

#include <algorithm>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace multicontact {

void validateSupport(Support& s) {
  const std::string who = "support '" + s.name + "'";
  if (s.name.empty()) throw std::invalid_argument("a support needs a name");
  if (!s.point.allFinite()) throw std::invalid_argument(who + ": point is not finite");
  if (!s.R_link.allFinite() || (s.R_link.transpose() * s.R_link - Matrix3d::Identity()).norm() > 1e-6 ||
      s.R_link.determinant() < 0)
    throw std::invalid_argument(who + ": the support frame is not a rotation (columns x, y in the sole, "
                                      "z the normal into the robot, right-handed)");
  // re-orthonormalise what passed the 1e-6 test
  Eigen::JacobiSVD<Matrix3d> svd(s.R_link, Eigen::ComputeFullU | Eigen::ComputeFullV);
  s.R_link = svd.matrixU() * svd.matrixV().transpose();
  if (!std::isfinite(s.mu) || s.mu <= 0) throw std::invalid_argument(who + ": friction coefficient mu must be finite and > 0");
  if (!std::isfinite(s.f_min) || s.f_min < 0) throw std::invalid_argument(who + ": f_min must be finite and >= 0");
  if (s.type == SupportType::Plane) {
    if (!std::isfinite(s.half_x) || !std::isfinite(s.half_y) || s.half_x <= 0 || s.half_y <= 0)
      throw std::invalid_argument(who + ": a plane support needs the sole's half sizes X, Y > 0 [m]");
  } else if (!std::isfinite(s.half_x) || !std::isfinite(s.half_y) || s.half_x < 0 || s.half_y < 0) {
    throw std::invalid_argument(who + ": half sizes must be finite and >= 0");
  }
}

int activeSupportRows(const std::vector<Support>& supports) {
  int m = 0;
  for (const auto& s : supports)
    if (s.active) m += s.rows();
  return m;
}

void checkRowBudget(const RobotModel& model, const std::vector<Contact>& contacts,
                    const std::vector<Support>& supports) {
  const int ms = activeSupportRows(supports), mc = activeRows(contacts);
  if (ms + mc > model.nv()) {
    std::ostringstream os;
    os << "the active supports [";
    const char* sep = "";
    for (const auto& s : supports)
      if (s.active) os << sep << s.name << " (" << s.rows() << ")", sep = ", ";
    os << "] (" << ms << " rows) and contacts [";
    sep = "";
    for (const auto& c : contacts)
      if (c.active) os << sep << c.name << " (" << c.rows() << ")", sep = ", ";
    os << "] (" << mc << " rows) have " << ms + mc << " rows but the robot has only " << model.nv()
       << " degrees of freedom";
    throw std::invalid_argument(os.str());
  }
  for (size_t i = 0; i < supports.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (supports[i].active && supports[j].active && supports[i].link == supports[j].link)
        throw std::invalid_argument("supports '" + supports[j].name + "' and '" + supports[i].name +
                                    "' are both on link '" + model.links()[supports[i].link].name +
                                    "': their rows are not independent (two points on one body give 5 "
                                    "independent rows, not 6); model a sole as one plane support");
  for (const auto& s : supports) {
    if (!s.active || s.type != SupportType::Plane) continue;
    for (const auto& c : contacts)
      if (c.active && c.link == s.link)
        throw std::invalid_argument("contact '" + c.name + "' is on link '" + model.links()[c.link].name +
                                    "', which support '" + s.name + "' holds still: it cannot be force-controlled");
  }
  // Hall's condition over supports and contacts together (contacts.hpp: movedOnlyByJointsOf)
  auto check = [&](int link) {
    const Link& L = model.links()[link];
    auto within = [&](int other) { return movedOnlyByJointsOf(model, other, link); };
    int rows = 0;
    for (const auto& o : supports)
      if (o.active && within(o.link)) rows += o.rows();
    for (const auto& o : contacts)
      if (o.active && within(o.link)) rows += o.rows();
    if (rows <= static_cast<int>(L.support.size())) return;
    std::string names;
    for (const auto& o : supports)
      if (o.active && within(o.link)) names += (names.empty() ? "" : ", ") + o.name;
    for (const auto& o : contacts)
      if (o.active && within(o.link)) names += (names.empty() ? "" : ", ") + o.name;
    std::ostringstream os;
    os << "supports and contacts [" << names << "] put " << rows << " rows on link '" << L.name
       << "' and the links before it, but only " << L.support.size()
       << " joint degree(s) of freedom move it: their rows are not independent (model a sole as one "
          "plane support, not as several point supports)";
    throw std::invalid_argument(os.str());
  };
  for (const auto& s : supports)
    if (s.active) check(s.link);
  for (const auto& c : contacts)
    if (c.active) check(c.link);
}

SupportSpace::SupportSpace(int nv, int n)
    : Js(RowMatrixXd::Zero(n, nv)),
      bias(VectorXd::Zero(n)),
      velocity(VectorXd::Zero(n)),
      angular(VectorXd::Zero(n)),
      W(RowMatrixXd::Zero(n, nv)),
      Lambda_inv(MatrixXd::Zero(n, n)),
      Lambda(MatrixXd::Zero(n, n)),
      f0(VectorXd::Zero(n)),
      e(Eigen::RowVectorXd::Zero(nv)),
      size(VectorXd::Zero(n)),
      max_size(VectorXd::Zero(n)),
      tmp(VectorXd::Zero(n)),
      tmp2(VectorXd::Zero(n)),
      lo(n, 0),
      hi(n, nv),
      inv(n) {}

void supportJacobian(const RobotModel& model, const RobotData& data,
                     const std::vector<Support>& supports, SupportSpace& ss) {
  int r = 0;
  Matrix3d Rl, Rs;
  Vector3d pl, p, vel, acc, w, wacc;
  for (const auto& s : supports) {
    if (!s.active) continue;
    const std::vector<int>& cols = model.links()[s.link].support;
    int lo = model.nv(), hi = 0;
    for (int c : cols) lo = std::min(lo, c), hi = std::max(hi, c + 1);
    if (hi <= lo) lo = hi = 0;  // a link no joint moves: an all-zero row
    for (int j = 0; j < s.rows(); ++j) ss.lo[r + j] = lo, ss.hi[r + j] = hi;
    linkPose(model, data, s.link, Rl, pl);
    Rs.noalias() = Rl * s.R_link;  // support axes in the world
    pointState(model, data, s.link, s.point, p, vel, acc);
    for (int j = 0; j < 3; ++j, ++r) {
      const Vector3d a = Rs.col(j);
      pointRow(model, data, s.link, p, a, ss.Js.row(r));
      ss.bias(r) = a.dot(acc);
      ss.velocity(r) = a.dot(vel);
      ss.angular(r) = 0.0;
    }
    if (s.type == SupportType::Point) continue;
    angularState(model, data, s.link, w, wacc);
    for (int j = 0; j < 3; ++j, ++r) {
      const Vector3d a = Rs.col(j);
      angularRow(model, data, s.link, a, ss.Js.row(r));
      ss.bias(r) = a.dot(wacc);
      ss.velocity(r) = a.dot(w);
      ss.angular(r) = 1.0;
    }
  }
  ss.m = r;
}

void computeSupportSpace(const RobotModel& model, const RobotData& rd, SupportSpace& ss,
                         const RankOptions& rank) {
  const int m = ss.m;
  if (m == 0) {
    ss.report = RankReport{};
    return;
  }
  auto r = ss.tmp.head(m);
  for (int i = 0; i < m; ++i) {
    ss.W.row(i) = ss.Js.row(i);
    rightSolveTree(rd.L, model.dofParent(), ss.W.row(i));
    const int lo = ss.lo[i], n = ss.hi[i] - lo;
    r(i) = ss.W.row(i).segment(lo, n).dot(rd.h_w.segment(lo, n)) - ss.bias(i);  // J_s A^-1 h - a_s
  }
  auto Linv = ss.Lambda_inv.topLeftCorner(m, m);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j <= i; ++j) {
      const int lo = std::max(ss.lo[i], ss.lo[j]), n = std::min(ss.hi[i], ss.hi[j]) - lo;
      Linv(i, j) = Linv(j, i) = n > 0 ? ss.W.row(i).segment(lo, n).dot(ss.W.row(j).segment(lo, n)) : 0.0;
    }
  for (int i = 0; i < m; ++i) ss.max_size(i) = ss.angular(i) > 0 ? rank.max_inertia : rank.max_mass;
  ss.size.head(m) = Linv.diagonal();
  auto Lambda = ss.Lambda.topLeftCorner(m, m);
  ss.report = robustInverse(Linv, Lambda, ss.inv, RankStrategy::Damped, rank.tolerance, ss.size.head(m),
                            ss.max_size.head(m));
  auto f0 = ss.f0.head(m);
  f0.noalias() = -Lambda.lazyProduct(r);
  ss.e = rd.h_w;
  for (int i = 0; i < m; ++i) {
    const int lo = ss.lo[i], n = ss.hi[i] - lo;
    ss.e.segment(lo, n).noalias() += f0(i) * ss.W.row(i).segment(lo, n);
  }
}

void projectOnSupports(SupportSpace& ss, int k, RowMatrixXd& W) {
  const int m = ss.m;
  if (m == 0) return;
  auto c = ss.tmp.head(m);
  auto d = ss.tmp2.head(m);
  auto Lambda = ss.Lambda.topLeftCorner(m, m);
  // one column range for all support rows (their union): outside its own range a support
  // row of W is exactly zero, so the products below are those of the row-wise ranges, done
  // as matrix-vector products
  int lo = ss.lo[0], hi = ss.hi[0];
  for (int j = 1; j < m; ++j) lo = std::min(lo, ss.lo[j]), hi = std::max(hi, ss.hi[j]);
  if (hi <= lo) return;
  const auto Ws = ss.W.topRows(m).middleCols(lo, hi - lo);
  for (int i = 0; i < k; ++i) {
    auto w = W.row(i).segment(lo, hi - lo);
    c.noalias() = Ws * w.transpose();
    d.noalias() = Lambda.lazyProduct(c);
    w.noalias() -= d.transpose() * Ws;
  }
}

}  // namespace multicontact
