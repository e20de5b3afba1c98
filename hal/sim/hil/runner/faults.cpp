// Loading the HIL fault-injection file (see faults.hpp).
#include "hal/sim/hil/runner/faults.hpp"

#include <algorithm>

#include "shared/config/yaml_reader.hpp"

namespace vigil::hil {
namespace {

using config::Range;
using config::YamlNode;

void check_camera(const YamlNode& key_node, const std::string& id,
                  const std::vector<std::string>& ids, bool allow_all) {
  if (allow_all && id == "all") return;
  if (std::find(ids.begin(), ids.end(), id) != ids.end()) return;
  std::string list;
  for (const auto& c : ids)
    list += (list.empty() ? "" : ", ") + c;
  key_node.fail("no camera '" + id + "' in the scenario (cameras: " + list +
                (allow_all ? "; or all)" : ")"));
}

HilFaults parse(const YamlNode& root, const std::vector<std::string>& ids) {
  HilFaults f;
  root.expect_keys({"seed", "cameras", "datagrams", "controller_link", "levels"});
  if (auto s = root.find("seed")) f.seed = s->as_unsigned();
  if (auto cams = root.find("cameras")) {
    for (const auto& node : cams->items()) {
      node.expect_keys({"id", "kill_at_s", "pause_at_s", "pause_s"});
      const std::string id = node.get("id").as_string();
      check_camera(node.get("id"), id, ids, false);
      if (f.cameras.count(id) != 0) node.get("id").fail("camera '" + id + "' listed twice");
      CameraFault c;
      if (auto k = node.find("kill_at_s")) c.kill_at_s = k->as_number(Range::non_negative());
      if (auto p = node.find("pause_at_s")) c.pause_at_s = p->as_number(Range::non_negative());
      c.pause_s = node.number_or("pause_s", 0.0, Range::non_negative());
      if (node.has("pause_s") && !c.pause_at_s) node.fail("pause_s needs pause_at_s");
      f.cameras[id] = c;
    }
  }
  if (auto dg = root.find("datagrams")) {
    for (const auto& node : dg->items()) {
      node.expect_keys({"camera", "drop", "corrupt", "duplicate", "delay", "delay_s"});
      const std::string id = node.get("camera").as_string();
      check_camera(node.get("camera"), id, ids, true);
      if (f.datagrams.count(id) != 0) node.get("camera").fail("camera '" + id + "' listed twice");
      DatagramFaults d;
      const Range rate = Range::closed(0.0, 1.0);
      d.drop = node.number_or("drop", 0.0, rate);
      d.corrupt = node.number_or("corrupt", 0.0, rate);
      d.duplicate = node.number_or("duplicate", 0.0, rate);
      d.delay = node.number_or("delay", 0.0, rate);
      d.delay_s = node.number_or("delay_s", 0.05, Range::closed(0.0, 10.0));
      f.datagrams[id] = d;
    }
  }
  if (auto link = root.find("controller_link")) {
    link->expect_keys({"cut_at_s"});
    f.link_cut_at_s = link->get("cut_at_s").as_number(Range::non_negative());
  }
  if (auto levels = root.find("levels")) {
    for (const auto& node : levels->items()) {
      node.expect_keys({"camera", "at_s", "level"});
      LevelChange c;
      c.camera = node.get("camera").as_string();
      check_camera(node.get("camera"), c.camera, ids, false);
      c.at_s = node.get("at_s").as_number(Range::non_negative());
      c.level = static_cast<int>(node.get("level").as_integer(0, 5));
      f.levels.push_back(c);
    }
  }
  return f;
}

}  // namespace

DatagramFaults HilFaults::datagrams_of(const std::string& camera) const {
  if (auto it = datagrams.find(camera); it != datagrams.end()) return it->second;
  if (auto it = datagrams.find("all"); it != datagrams.end()) return it->second;
  return {};
}

HilFaults load_faults(const std::string& path, const std::vector<std::string>& camera_ids) {
  return parse(YamlNode::load_file(path), camera_ids);
}

HilFaults parse_faults(const std::string& text, const std::string& source_name,
                       const std::vector<std::string>& camera_ids) {
  return parse(YamlNode::parse(text, source_name), camera_ids);
}

}  // namespace vigil::hil
