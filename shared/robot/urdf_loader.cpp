// URDF -> KinematicModel with liburdfdom (host set-up only; the firmware gets the fixed-size
// model). urdfdom reports its errors through console_bridge: they are captured here (never
// printed) and become the reason of a config::Error that names file, line, element and reason.

#include "shared/robot/urdf_loader.hpp"

#include <urdf_parser/urdf_parser.h>

#include <console_bridge/console.h>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <string_view>
#include <vector>

namespace vigil::robot {
namespace {

// All errors leave through here (one place to build the message).
[[noreturn]] void fail_with(const std::string& file, int line, const std::string& key,
                            const std::string& reason) {
  throw config::Error(file, line, key, reason);
}

// ---- where an element is in the text --------------------------------------------------------

bool at(const std::string& s, std::size_t i, std::string_view what) {
  return s.compare(i, what.size(), what) == 0;
}

// Value of attribute `attr` in the text of one start tag ("<joint name='x' type='y'>"), or "".
std::string attribute(std::string_view tag, std::string_view attr) {
  std::size_t i = 0;
  while ((i = tag.find(attr, i)) != std::string_view::npos) {
    const bool starts = i > 0 && std::isspace(static_cast<unsigned char>(tag[i - 1]));
    std::size_t j = i + attr.size();
    while (j < tag.size() && std::isspace(static_cast<unsigned char>(tag[j])))
      ++j;
    if (starts && j < tag.size() && tag[j] == '=') {
      ++j;
      while (j < tag.size() && std::isspace(static_cast<unsigned char>(tag[j])))
        ++j;
      if (j < tag.size() && (tag[j] == '"' || tag[j] == '\'')) {
        const std::size_t end = tag.find(tag[j], j + 1);
        if (end != std::string_view::npos) return std::string(tag.substr(j + 1, end - j - 1));
      }
    }
    i += attr.size();
  }
  return {};
}

// 1-based line of the element <tag name="name"> that is a direct child of the document's root
// element (<robot>), or 0 when it is not found. A small scanner: comments, CDATA, processing
// instructions and declarations are skipped, so a <joint> inside <transmission> or a commented
// out one is not mistaken for the real element.
int element_line(const std::string& xml, std::string_view tag, std::string_view name) {
  int line = 1;
  int depth = 0;
  std::size_t i = 0;
  const auto skip_to = [&](std::string_view end) {
    const std::size_t e = xml.find(end, i);
    const std::size_t stop = e == std::string::npos ? xml.size() : e + end.size();
    for (; i < stop; ++i)
      line += xml[i] == '\n';
  };
  while (i < xml.size()) {
    if (xml[i] != '<') {
      line += xml[i] == '\n';
      ++i;
      continue;
    }
    if (at(xml, i, "<!--")) {
      skip_to("-->");
    } else if (at(xml, i, "<![CDATA[")) {
      skip_to("]]>");
    } else if (at(xml, i, "<?")) {
      skip_to("?>");
    } else if (at(xml, i, "<!")) {
      skip_to(">");
    } else if (at(xml, i, "</")) {
      --depth;
      skip_to(">");
    } else {
      const int tag_line = line;
      const std::size_t begin = i;
      char quote = 0;  // '>' inside a quoted attribute value does not end the tag
      for (++i; i < xml.size(); ++i) {
        const char c = xml[i];
        line += c == '\n';
        if (quote != 0) {
          if (c == quote) quote = 0;
        } else if (c == '"' || c == '\'') {
          quote = c;
        } else if (c == '>') {
          break;
        }
      }
      const std::string_view text(xml.data() + begin, std::min(i, xml.size()) - begin);
      ++i;
      const bool self_closing = !text.empty() && text.back() == '/';
      std::size_t name_end = 1;
      while (name_end < text.size() && !std::isspace(static_cast<unsigned char>(text[name_end])) &&
             text[name_end] != '/') {
        ++name_end;
      }
      if (depth == 1 && text.substr(1, name_end - 1) == tag && attribute(text, "name") == name) {
        return tag_line;
      }
      if (!self_closing) ++depth;
    }
  }
  return 0;
}

// ---- errors ---------------------------------------------------------------------------------

std::string joint_key(const std::string& name) {
  return "joint '" + name + "'";
}
std::string link_key(const std::string& name) {
  return "link '" + name + "'";
}

struct Context {
  const std::string& xml;
  const std::string& source;

  [[noreturn]] void joint_error(const std::string& name, const std::string& reason) const {
    fail_with(source, element_line(xml, "joint", name), joint_key(name), reason);
  }
  [[noreturn]] void link_error(const std::string& name, const std::string& reason) const {
    fail_with(source, element_line(xml, "link", name), link_key(name), reason);
  }
};

// urdfdom names the element in brackets or quotes: "Joint [j] has no known type [ball]",
// "link 'l' is not unique.", "Could not parse collision element for Link [l]". The first message
// that names one gives the key (and, through the scanner, the line).
bool element_in_message(const std::string& msg, std::string& kind, std::string& name) {
  for (const char* k : {"joint", "link", "Joint", "Link"}) {
    std::size_t pos = 0;
    while ((pos = msg.find(k, pos)) != std::string::npos) {
      std::size_t j = pos + std::strlen(k);
      while (j < msg.size() && msg[j] == ' ')
        ++j;
      if (j < msg.size() && (msg[j] == '[' || msg[j] == '\'')) {
        const char close = msg[j] == '[' ? ']' : '\'';
        const std::size_t end = msg.find(close, j + 1);
        if (end != std::string::npos && end > j + 1) {
          kind = (k[0] == 'j' || k[0] == 'J') ? "joint" : "link";
          name = msg.substr(j + 1, end - j - 1);
          return true;
        }
      }
      pos = j;
    }
  }
  return false;
}

[[noreturn]] void parse_failure(const Context& ctx, const std::vector<std::string>& messages) {
  std::string details;
  for (const std::string& m : messages)
    details += (details.empty() ? "" : "; ") + m;
  if (details.empty()) details = "no details given";
  std::string kind, name;
  for (const std::string& m : messages) {
    if (element_in_message(m, kind, name)) {
      const int line = element_line(ctx.xml, kind, name);
      fail_with(ctx.source, line, kind + " '" + name + "'",
                "invalid URDF (urdfdom: " + details + ")");
    }
  }
  // XML syntax errors come from TinyXML through urdfdom without a position: line unknown (0).
  fail_with(ctx.source, 0, "",
            "not a valid URDF document, line unknown (urdfdom: " + details + ")");
}

// console_bridge's output handler is process-global: parse one document at a time. The handler
// is a static object so that console_bridge's "previous handler" pointer never dangles.
class CapturingHandler final : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) messages.push_back(text);
  }
  std::vector<std::string> messages;
};

urdf::ModelInterfaceSharedPtr parse_with_urdfdom(const std::string& xml,
                                                 std::vector<std::string>& messages) {
  static std::mutex mutex;
  static CapturingHandler handler;
  const std::lock_guard<std::mutex> lock(mutex);
  handler.messages.clear();
  console_bridge::OutputHandler* const previous = console_bridge::getOutputHandler();
  const console_bridge::LogLevel previous_level = console_bridge::getLogLevel();
  console_bridge::useOutputHandler(&handler);
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_ERROR);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {  // urdfdom throws for some malformed values
    handler.messages.emplace_back(e.what());
    model.reset();
  }
  console_bridge::useOutputHandler(previous);
  console_bridge::setLogLevel(previous_level);
  messages = handler.messages;
  return model;
}

// ---- conversion -----------------------------------------------------------------------------

geo::Pose to_pose(const urdf::Pose& p) {
  geo::Pose out = geo::Pose::Identity();
  double x = 0, y = 0, z = 0, w = 1;
  p.rotation.getQuaternion(x, y, z, w);
  out.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  out.translation() = geo::Vec3(p.position.x, p.position.y, p.position.z);
  return out;
}

bool finite_pose(const urdf::Pose& p) {
  double x = 0, y = 0, z = 0, w = 1;
  p.rotation.getQuaternion(x, y, z, w);
  return std::isfinite(p.position.x) && std::isfinite(p.position.y) &&
         std::isfinite(p.position.z) && std::isfinite(x) && std::isfinite(y) && std::isfinite(z) &&
         std::isfinite(w);
}

bool copy_name(const std::string& s, Name& out) {
  if (s.size() >= out.size()) return false;
  out.fill('\0');
  s.copy(out.data(), s.size());
  return true;
}

std::string too_long(const std::string& s) {
  return "name '" + s + "' is longer than " + std::to_string(kNameLength - 1) + " characters";
}

const char* type_name(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    case urdf::Joint::FIXED:
      return "fixed";
    default:
      return "unknown";
  }
}

void convert_joint(const Context& ctx, const urdf::Joint& uj, Joint& j) {
  const std::string& name = uj.name;
  if (!copy_name(name, j.name)) ctx.joint_error(name, too_long(name));
  if (!finite_pose(uj.parent_to_joint_origin_transform)) {
    ctx.joint_error(name, "origin is not finite");
  }
  j.origin = to_pose(uj.parent_to_joint_origin_transform);
  switch (uj.type) {
    case urdf::Joint::FIXED:
      j.type = JointType::kFixed;
      return;
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS:
      j.type = JointType::kRevolute;
      break;
    case urdf::Joint::PRISMATIC:
      j.type = JointType::kPrismatic;
      break;
    case urdf::Joint::FLOATING:
    case urdf::Joint::PLANAR:
      ctx.joint_error(name, std::string("joint type '") + type_name(uj.type) +
                                "' is not supported (supported: revolute, continuous, prismatic, "
                                "fixed)");
    default:
      ctx.joint_error(name,
                      "unknown joint type (supported: revolute, continuous, prismatic, fixed)");
  }
  if (uj.mimic) {
    ctx.joint_error(name, "mimic joints are not supported: give the joint its own value");
  }
  const geo::Vec3 axis(uj.axis.x, uj.axis.y, uj.axis.z);
  const double len = axis.norm();
  if (!std::isfinite(len) || len < 1e-9) ctx.joint_error(name, "axis has zero length");
  j.axis = axis / len;

  const std::string unit = j.type == JointType::kPrismatic ? "m" : "rad";
  if (!uj.limits) ctx.joint_error(name, "missing <limit> (the velocity limit is needed)");
  if (uj.type == urdf::Joint::CONTINUOUS) {
    j.lower = -std::numeric_limits<double>::infinity();
    j.upper = std::numeric_limits<double>::infinity();
  } else {
    j.lower = uj.limits->lower;
    j.upper = uj.limits->upper;
    if (!std::isfinite(j.lower) || !std::isfinite(j.upper) || j.lower > j.upper) {
      ctx.joint_error(name, "limits lower " + std::to_string(j.lower) + " " + unit + " > upper " +
                                std::to_string(j.upper) + " " + unit + " (or not finite)");
    }
  }
  j.velocity_limit = uj.limits->velocity;
  // Speed bounds of the robot's motion come from this; zero would claim the robot cannot move.
  if (!std::isfinite(j.velocity_limit) || j.velocity_limit <= 0.0) {
    ctx.joint_error(name, "velocity limit must be positive, got " +
                              std::to_string(j.velocity_limit) + " " + unit + "/s");
  }
}

// Collision elements of a link: urdfdom keeps all of them in collision_array (and the first
// also in `collision`).
std::vector<urdf::CollisionSharedPtr> collisions_of(const urdf::Link& l) {
  if (!l.collision_array.empty()) return l.collision_array;
  if (l.collision) return {l.collision};
  return {};
}

bool positive(double v) {
  return std::isfinite(v) && v > 0.0;
}

// A mesh cannot become a fixed primitive; skipping it would leave that part of the robot out of
// the distance computation, so a mesh is refused even next to primitives.
void check_no_meshes(const Context& ctx, const std::string& link_name,
                     const std::vector<urdf::CollisionSharedPtr>& cols) {
  std::size_t meshes = 0, first = cols.size();
  for (std::size_t i = 0; i < cols.size(); ++i) {
    if (cols[i] && cols[i]->geometry && cols[i]->geometry->type == urdf::Geometry::MESH) {
      ++meshes;
      first = std::min(first, i);
    }
  }
  if (meshes == 0) return;
  const std::string file = static_cast<const urdf::Mesh&>(*cols[first]->geometry).filename;
  if (meshes == cols.size()) {
    ctx.link_error(link_name, "collision geometry is a mesh only ('" + file +
                                  "'): give primitives (box, cylinder, sphere) that enclose the "
                                  "link");
  }
  ctx.link_error(link_name, "collision " + std::to_string(first + 1) + " of " +
                                std::to_string(cols.size()) + " is a mesh ('" + file +
                                "'): meshes are not supported, replace it by enclosing "
                                "primitives (box, cylinder, sphere)");
}

Primitive convert_collision(const Context& ctx, const std::string& link_name, int link,
                            std::size_t index, std::size_t count, const urdf::Collision& c) {
  const std::string which =
      "collision " + std::to_string(index + 1) + " of " + std::to_string(count);
  if (!c.geometry) ctx.link_error(link_name, which + " has no geometry");
  if (!finite_pose(c.origin)) ctx.link_error(link_name, which + ": origin is not finite");
  const geo::Pose t = to_pose(c.origin);
  Primitive p;
  p.link = link;
  switch (c.geometry->type) {
    case urdf::Geometry::SPHERE: {
      const auto& s = static_cast<const urdf::Sphere&>(*c.geometry);
      if (!positive(s.radius))
        ctx.link_error(link_name, which + ": sphere radius must be positive");
      p.kind = PrimitiveKind::kSphere;
      p.a = t.translation();
      p.radius = s.radius;
      break;
    }
    case urdf::Geometry::CYLINDER: {
      // URDF cylinder: axis local z, centred, length L, radius r. The capsule on the segment
      // z in [-L/2, L/2] with radius r contains it (its round caps reach r beyond: conservative).
      const auto& cy = static_cast<const urdf::Cylinder&>(*c.geometry);
      if (!positive(cy.radius) || !std::isfinite(cy.length) || cy.length < 0.0) {
        ctx.link_error(link_name, which + ": cylinder needs radius > 0 and length >= 0");
      }
      p.kind = PrimitiveKind::kCapsule;
      p.a = t * geo::Vec3(0, 0, -0.5 * cy.length);
      p.b = t * geo::Vec3(0, 0, 0.5 * cy.length);
      p.radius = cy.radius;
      break;
    }
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(*c.geometry);
      const geo::Vec3 size(b.dim.x, b.dim.y, b.dim.z);
      if (!size.allFinite() || (size.array() < 0.0).any() || !(size.maxCoeff() > 0.0)) {
        ctx.link_error(link_name, which + ": box size must be finite, >= 0 and not all zero");
      }
      p.kind = PrimitiveKind::kBox;
      p.box_pose = t;
      p.half_extents = 0.5 * size;
      break;
    }
    case urdf::Geometry::MESH:  // refused by check_no_meshes() before
    default:
      ctx.link_error(link_name, which + ": unknown geometry type");
  }
  return p;
}

KinematicModel convert(const Context& ctx, const urdf::ModelInterface& um) {
  KinematicModel km;
  // The robot name is only a label: truncate rather than refuse.
  const std::string robot_name = um.getName().substr(0, kNameLength - 1);
  copy_name(robot_name, km.name);

  const urdf::LinkConstSharedPtr root = um.getRoot();
  if (!root) fail_with(ctx.source, 0, "robot", "no root link");

  // Depth-first pre-order from the root (siblings in urdfdom's order: by joint name), so that
  // parents come before children. Trees of any shape are fine.
  std::vector<const urdf::Link*> order;
  std::vector<const urdf::Link*> stack{root.get()};
  while (!stack.empty()) {
    const urdf::Link* l = stack.back();
    stack.pop_back();
    order.push_back(l);
    for (auto it = l->child_links.rbegin(); it != l->child_links.rend(); ++it) {
      stack.push_back(it->get());
    }
  }
  const std::size_t n_links = order.size();
  std::size_t n_movable = 0, n_primitives = 0;
  for (const urdf::Link* l : order) {
    if (l->parent_joint && l->parent_joint->type != urdf::Joint::FIXED) ++n_movable;
    n_primitives += collisions_of(*l).size();
  }

  std::size_t primitive = 0;
  for (std::size_t li = 0; li < n_links; ++li) {
    const urdf::Link& ul = *order[li];
    if (li >= static_cast<std::size_t>(kMaxLinks)) {
      ctx.link_error(ul.name, "link " + std::to_string(li + 1) + " exceeds the capacity of " +
                                  std::to_string(kMaxLinks) + " links (the robot has " +
                                  std::to_string(n_links) + ")");
    }
    Link& link = km.links[li];
    if (!copy_name(ul.name, link.name)) ctx.link_error(ul.name, too_long(ul.name));
    if (ul.parent_joint) {
      const urdf::Joint& uj = *ul.parent_joint;
      const int ji = km.joint_count;
      Joint& j = km.joints[ji];
      convert_joint(ctx, uj, j);
      if (j.type != JointType::kFixed) {
        if (km.dof >= kMaxJoints) {
          ctx.joint_error(uj.name, "movable joint " + std::to_string(km.dof + 1) +
                                       " exceeds the capacity of " + std::to_string(kMaxJoints) +
                                       " movable joints (the robot has " +
                                       std::to_string(n_movable) + ")");
        }
        j.q_index = km.dof++;
      }
      j.child_link = static_cast<int>(li);
      j.parent_link = -1;
      for (std::size_t p = 0; p < li; ++p) {
        if (order[p]->name == uj.parent_link_name) j.parent_link = static_cast<int>(p);
      }
      if (j.parent_link < 0) ctx.joint_error(uj.name, "parent link not found before the child");
      link.parent_joint = ji;
      ++km.joint_count;
    }
    const std::vector<urdf::CollisionSharedPtr> cols = collisions_of(ul);
    check_no_meshes(ctx, ul.name, cols);
    for (std::size_t ci = 0; ci < cols.size(); ++ci) {
      if (!cols[ci]) continue;
      if (primitive >= static_cast<std::size_t>(kMaxPrimitives)) {
        ctx.link_error(ul.name, "collision primitive " + std::to_string(primitive + 1) +
                                    " exceeds the capacity of " + std::to_string(kMaxPrimitives) +
                                    " primitives (the robot has " + std::to_string(n_primitives) +
                                    ")");
      }
      km.primitives[primitive++] =
          convert_collision(ctx, ul.name, static_cast<int>(li), ci, cols.size(), *cols[ci]);
    }
    ++km.link_count;
  }
  km.primitive_count = static_cast<int>(primitive);
  return km;
}

}  // namespace

KinematicModel parse_urdf(const std::string& xml, const std::string& source_name) {
  const Context ctx{xml, source_name};
  std::vector<std::string> messages;
  const urdf::ModelInterfaceSharedPtr model = parse_with_urdfdom(xml, messages);
  // urdfdom 3.0 logs an error and carries on without an element it cannot parse (e.g. a
  // <collision> with radius='abc' is dropped): the model would miss part of the robot. Any error
  // it reports therefore fails the load, even when it returned a model.
  if (!model || !messages.empty()) parse_failure(ctx, messages);
  return convert(ctx, *model);
}

KinematicModel load_urdf(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) fail_with(path, 0, "", "file not found");
  if (std::filesystem::is_directory(status)) {
    fail_with(path, 0, "", "is a directory, not a URDF file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) fail_with(path, 0, "", std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail_with(path, 0, "", std::string("cannot read: ") + std::strerror(errno));
  return parse_urdf(text.str(), path);
}

}  // namespace vigil::robot
