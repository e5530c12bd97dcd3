#include "multicontact/contacts.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace multicontact {

namespace {
void normalise(const std::string& what, const std::string& name, Vector3d& v) {
  if (!v.allFinite())
    throw std::invalid_argument("contact '" + name + "': " + what + " is not finite");
  const double n = v.norm();
  if (n < 1e-9) throw std::invalid_argument("contact '" + name + "': " + what + " is zero");
  v /= n;
}
}  // namespace

void validateContactGeometry(const std::string& name, ContactType type, Vector3d& point,
                             Vector3d& normal, Vector3d& axis1, Vector3d& axis2) {
  if (!point.allFinite())
    throw std::invalid_argument("contact '" + name + "': point is not finite");
  normalise("normal", name, normal);
  constexpr double kOrtho = 1e-6;
  if (type != ContactType::Point) {
    normalise("moment axis 1", name, axis1);
    if (std::abs(axis1.dot(normal)) > kOrtho)
      throw std::invalid_argument("contact '" + name +
                                  "': moment axis 1 is not orthogonal to the normal");
  }
  if (type == ContactType::Plane) {
    normalise("moment axis 2", name, axis2);
    if (std::abs(axis2.dot(normal)) > kOrtho)
      throw std::invalid_argument("contact '" + name +
                                  "': moment axis 2 is not orthogonal to the normal");
    if (std::abs(axis2.dot(axis1)) > kOrtho)
      throw std::invalid_argument("contact '" + name +
                                  "': moment axis 2 is not orthogonal to moment axis 1");
  }
}

int activeRows(const std::vector<Contact>& contacts) {
  int m = 0;
  for (const auto& c : contacts)
    if (c.active) m += c.rows();
  return m;
}

bool movedOnlyByJointsOf(const RobotModel& model, int link_a, int link_b) {
  const auto& b = model.links()[link_b].support;
  for (int x : model.links()[link_a].support) {
    bool found = false;
    for (int y : b) found = found || x == y;
    if (!found) return false;
  }
  return true;
}

void checkControllability(const RobotModel& model, const std::vector<Contact>& contacts) {
  const int m = activeRows(contacts);
  if (m > model.nv()) {
    std::ostringstream os;
    os << "the active contacts [";
    const char* sep = "";
    for (const auto& c : contacts)
      if (c.active) os << sep << c.name << " (" << c.rows() << ")", sep = ", ";
    os << "] have " << m << " rows but the robot has only " << model.nv()
       << " degrees of freedom: at most " << model.nv() << " contact forces can be controlled";
    throw std::invalid_argument(os.str());
  }
  // Allocation-free unless it fails (it runs when contacts are switched on between cycles).
  for (const auto& c : contacts) {
    if (!c.active) continue;
    const Link& L = model.links()[c.link];
    int rows = 0;
    for (const auto& o : contacts)
      if (o.active && movedOnlyByJointsOf(model, o.link, c.link)) rows += o.rows();
    if (rows > static_cast<int>(L.support.size())) {
      std::string names;
      for (const auto& o : contacts)
        if (o.active && movedOnlyByJointsOf(model, o.link, c.link))
          names += (names.empty() ? "" : ", ") + o.name;
      std::ostringstream os;
      os << "contacts [" << names << "] put " << rows << " rows on link '" << L.name
         << "' and the links before it, but only " << L.support.size()
         << " joint(s) move it: those contact forces cannot all be controlled";
      throw std::invalid_argument(os.str());
    }
  }
}

int contactSpaceRows(const std::vector<Contact>& contacts, const std::vector<ContactState>& states) {
  int m = 0;
  for (size_t i = 0; i < contacts.size(); ++i)
    if (inContactSpace(contacts[i], states[i])) m += contacts[i].rows();
  return m;
}

void contactJacobian(const RobotModel& model, const RobotData& data,
                     const std::vector<Contact>& contacts, const std::vector<ContactState>& states,
                     RowMatrixXd& Jc,
                     Eigen::Ref<VectorXd> bias, Eigen::Ref<VectorXd> velocity,
                     Eigen::Ref<VectorXd> angular) {
  int r = 0;
  Vector3d p, vel, acc, w, wacc;
  for (size_t i = 0; i < contacts.size(); ++i) {
    const Contact& c = contacts[i];
    const ContactState& g = states[i];
    if (!inContactSpace(c, g)) continue;
    pointState(model, data, c.link, g.point, p, vel, acc);
    pointRow(model, data, c.link, p, g.normal, Jc.row(r));  // eq. 1: n^T J_v
    bias(r) = g.normal.dot(acc);
    velocity(r) = g.normal.dot(vel);
    angular(r) = 0.0;
    ++r;
    if (c.type == ContactType::Point) continue;
    angularState(model, data, c.link, w, wacc);
    angularRow(model, data, c.link, g.axis1, Jc.row(r));  // moment row (Fig. 4b)
    bias(r) = g.axis1.dot(wacc);
    velocity(r) = g.axis1.dot(w);
    angular(r) = 1.0;
    ++r;
    if (c.type == ContactType::Line) continue;
    angularRow(model, data, c.link, g.axis2, Jc.row(r));  // second moment row (Fig. 4c)
    bias(r) = g.axis2.dot(wacc);
    velocity(r) = g.axis2.dot(w);
    angular(r) = 1.0;
    ++r;
  }
}

}  // namespace multicontact
