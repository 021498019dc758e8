// Scenario YAML -> sim::Scenario.
#include "run/scenario_file.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "run/config.h"
#include "run/schema.h"
#include "stereonav/sim/sim_world.h"

namespace stereonav::app {

namespace {

constexpr double kDeg = 0.017453292519943295;
constexpr double kBig = 1e4;  // metres: coordinates beyond this are typos

sim::WorldBox make_box(double x0, double y0, double x1, double y1, double z0, double z1, std::uint32_t seed,
                       float texture = 1.f) {
  sim::WorldBox b;
  b.texture_strength = texture;
  b.box.min_m = {static_cast<float>(std::min(x0, x1)), static_cast<float>(std::min(y0, y1)), static_cast<float>(z0)};
  b.box.max_m = {static_cast<float>(std::max(x0, x1)), static_cast<float>(std::max(y0, y1)), static_cast<float>(z1)};
  b.texture_seed = seed;
  return b;
}

// [x_min, y_min, x_max, y_max] or [..., height] as a box standing on the floor.
sim::WorldBox box_from(Section& s, const std::string& key, const std::vector<double>& v, float floor_z,
                       double default_height, std::uint32_t seed, float texture) {
  if (v.size() != 4 && v.size() != 5) s.fail(key, "must be [x_min, y_min, x_max, y_max] or [..., height_m]");
  if (!(v[2] > v[0]) || !(v[3] > v[1])) s.fail(key, "needs x_max > x_min and y_max > y_min");
  const double h = v.size() == 5 ? v[4] : default_height;
  if (!(h > 0.0)) s.fail(key, "height_m must be > 0");
  return make_box(v[0], v[1], v[2], v[3], floor_z, floor_z + h, seed, texture);
}

std::vector<double> list_of(const io::yaml::Node& n, std::size_t min_n, std::size_t max_n) {
  std::vector<double> v;
  try {
    v = n.as_doubles();
  } catch (const io::yaml::YamlError&) {
    throw ConfigFileError(describe_key(n) + ": must be a list of numbers");
  }
  if (v.size() < min_n || v.size() > max_n) {
    throw ConfigFileError(describe_key(n) + ": must hold " + std::to_string(min_n) +
                          (max_n != min_n ? " to " + std::to_string(max_n) : std::string()) + " numbers");
  }
  for (double x : v) {
    if (!std::isfinite(x) || std::fabs(x) > kBig) throw ConfigFileError(describe_key(n) + ": numbers must be finite and within ±10 km");
  }
  return v;
}

const io::yaml::Node& require_sequence(const io::yaml::Node* n) {
  if (!n->is_sequence()) throw ConfigFileError(describe_key(*n) + ": must be a list");
  return *n;
}

}  // namespace

sim::Scenario parse_scenario(const std::string& text, const std::string& source) {
  const io::yaml::Node root = io::yaml::parse(text, source);
  sim::Scenario sc;
  Section top(&root, "");
  sc.name = top.text("name", "");
  if (sc.name.empty()) top.fail("name", "is required");
  sc.description = top.text("description", "");
  sc.time_limit_s = top.number("time_limit_s", sc.time_limit_s, 1.0, 3600.0);
  std::uint32_t seed = 1;
  float box_tex = 1.f;  // the pair camera's texture strength of boxes (events' add_box too)
  {
    Section w = top.sub("world");
    sc.floor_z_m = static_cast<float>(w.number("floor_z_m", 0.0, -10.0, 10.0));
    // Texture strengths (0..1, 1 = strongly textured; docs/simulator.md): only the pair camera sees them.
    sc.floor_texture_strength = static_cast<float>(w.number("floor_texture", 1.0, 0.0, 1.0));
    sc.ceiling_texture_strength = static_cast<float>(w.number("ceiling_texture", 1.0, 0.0, 1.0));
    const auto wall_tex = static_cast<float>(w.number("wall_texture", 1.0, 0.0, 1.0));
    box_tex = static_cast<float>(w.number("box_texture", 1.0, 0.0, 1.0));
    if (const io::yaml::Node* patches = w.child("floor_patches")) {
      for (const io::yaml::Node& item : require_sequence(patches).children()) {
        const std::vector<double> v = list_of(item, 5, 5);
        if (!(v[2] > v[0]) || !(v[3] > v[1]) || !(v[4] >= 0.0 && v[4] <= 1.0)) {
          throw ConfigFileError(describe_key(item) + ": a floor patch is [x_min, y_min, x_max, y_max, texture 0..1]");
        }
        sc.floor_patches.push_back(sim::FloorPatch{static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]),
                                                   static_cast<float>(v[3]), static_cast<float>(v[4])});
      }
      if (sc.floor_patches.size() > sim::Scene::kMaxFloorPatches) {
        w.fail("floor_patches", "at most " + std::to_string(sim::Scene::kMaxFloorPatches) + " patches");
      }
    }
    if (w.has("ceiling_z_m")) {
      sc.has_ceiling = true;
      sc.ceiling_z_m = static_cast<float>(w.number("ceiling_z_m", 2.6, sc.floor_z_m + 0.5, 50.0));
    }
    const double wall_h = w.number("wall_height_m", 1.5, 0.1, 20.0);
    const double wall_t = w.number("wall_thickness_m", 0.1, 0.01, 2.0);
    const std::vector<double> m = w.numbers("map_m", 4, -kBig, kBig);
    if (!m.empty()) {
      if (!(m[2] > m[0]) || !(m[3] > m[1])) w.fail("map_m", "needs x_max > x_min and y_max > y_min");
      sc.map_min_x_m = static_cast<float>(m[0]);
      sc.map_min_y_m = static_cast<float>(m[1]);
      sc.map_max_x_m = static_cast<float>(m[2]);
      sc.map_max_y_m = static_cast<float>(m[3]);
    }
    const std::vector<double> room = w.numbers("room", 4, -kBig, kBig);
    if (!room.empty()) {  // four walls, their inner faces on the room's edges
      if (!(room[2] > room[0]) || !(room[3] > room[1])) w.fail("room", "needs x_max > x_min and y_max > y_min");
      const double z0 = sc.floor_z_m, z1 = sc.floor_z_m + wall_h, t = wall_t;
      sc.boxes.push_back(make_box(room[0] - t, room[1] - t, room[2] + t, room[1], z0, z1, seed++, wall_tex));
      sc.boxes.push_back(make_box(room[0] - t, room[3], room[2] + t, room[3] + t, z0, z1, seed++, wall_tex));
      sc.boxes.push_back(make_box(room[0] - t, room[1], room[0], room[3], z0, z1, seed++, wall_tex));
      sc.boxes.push_back(make_box(room[2], room[1], room[2] + t, room[3], z0, z1, seed++, wall_tex));
    }
    if (const io::yaml::Node* walls = w.child("walls")) {
      for (const io::yaml::Node& item : require_sequence(walls).children()) {
        const std::vector<double> v = list_of(item, 4, 4);
        const bool along_x = v[1] == v[3], along_y = v[0] == v[2];
        if (along_x == along_y) throw ConfigFileError(describe_key(item) + ": a wall [x0, y0, x1, y1] must be axis-aligned and not a point");
        const double h = 0.5 * wall_t;
        sc.boxes.push_back(along_x ? make_box(v[0], v[1] - h, v[2], v[1] + h, sc.floor_z_m, sc.floor_z_m + wall_h, seed++, wall_tex)
                                   : make_box(v[0] - h, v[1], v[0] + h, v[3], sc.floor_z_m, sc.floor_z_m + wall_h, seed++, wall_tex));
      }
    }
    if (const io::yaml::Node* boxes = w.child("boxes")) {
      for (const io::yaml::Node& item : require_sequence(boxes).children()) {
        const std::vector<double> v = list_of(item, 4, 5);
        if (!(v[2] > v[0]) || !(v[3] > v[1])) throw ConfigFileError(describe_key(item) + ": needs x_max > x_min and y_max > y_min");
        const double hgt = v.size() == 5 ? v[4] : 1.0;
        if (!(hgt > 0.0)) throw ConfigFileError(describe_key(item) + ": height_m must be > 0");
        sc.boxes.push_back(make_box(v[0], v[1], v[2], v[3], sc.floor_z_m, sc.floor_z_m + hgt, seed++, box_tex));
      }
    }
    if (const io::yaml::Node* moving = w.child("moving")) {
      for (const io::yaml::Node& item : require_sequence(moving).children()) {
        Section ms(&item, item.path());
        sim::MovingBox mb;
        const std::vector<double> size = ms.numbers("size_m", 3, 0.05, 20.0);
        if (!size.empty()) {
          mb.size_x_m = static_cast<float>(size[0]);
          mb.size_y_m = static_cast<float>(size[1]);
          mb.height_m = static_cast<float>(size[2]);
        }
        const io::yaml::Node* path = ms.child("path_m");
        if (path == nullptr) ms.fail("path_m", "is required (a list of [x, y] points)");
        for (const io::yaml::Node& p : require_sequence(path).children()) {
          const std::vector<double> v = list_of(p, 2, 2);
          mb.path_x_m.push_back(static_cast<float>(v[0]));
          mb.path_y_m.push_back(static_cast<float>(v[1]));
        }
        if (mb.path_x_m.empty()) ms.fail("path_m", "needs at least one point");
        mb.speed_mps = static_cast<float>(ms.number("speed_mps", mb.speed_mps, 0.0, 10.0));
        mb.start_s = ms.number("start_s", 0.0, 0.0, 3600.0);
        mb.bounce = ms.flag("bounce", true);
        mb.texture_seed = seed++;
        mb.texture_strength = static_cast<float>(ms.number("texture", box_tex, 0.0, 1.0));
        ms.finish();
        sc.movers.push_back(mb);
      }
    }
    w.finish();
  }
  {
    Section r = top.sub("robot");
    const std::vector<double> start = r.numbers("start", 3, -kBig, kBig);
    if (start.empty()) r.fail("start", "is required: [x_m, y_m, yaw_deg]");
    sc.start_x_m = static_cast<float>(start[0]);
    sc.start_y_m = static_cast<float>(start[1]);
    sc.start_yaw_rad = static_cast<float>(start[2] * kDeg);
    const std::vector<double> goal = r.numbers("goal", 2, -kBig, kBig);
    if (!goal.empty()) {
      sc.has_goal = true;
      sc.goal_x_m = static_cast<float>(goal[0]);
      sc.goal_y_m = static_cast<float>(goal[1]);
    }
    for (const sim::WorldBox& b : sc.boxes) {
      if (b.appear_s <= 0.0 && sim::distance_to_box_m(b.box, sc.start_x_m, sc.start_y_m) <= 0.f) {
        r.fail("start", "lies inside a wall or box");
      }
    }
    r.finish();
  }
  if (const io::yaml::Node* events = top.child("events")) {
    for (const io::yaml::Node& item : require_sequence(events).children()) {
      Section es(&item, item.path());
      const double at = es.number("at_s", -1.0, 0.0, 3600.0);
      if (at < 0.0) es.fail("at_s", "is required");
      int kinds = 0;
      sim::ScenarioEvent e;
      e.at_s = at;
      const std::vector<double> add = es.numbers("add_box", 0, -kBig, kBig);
      if (!add.empty()) {
        ++kinds;
        sim::WorldBox b = box_from(es, "add_box", add, sc.floor_z_m, 1.0, seed++, box_tex);
        b.appear_s = at;
        sc.boxes.push_back(b);
      }
      const std::vector<double> ahead = es.numbers("add_box_ahead", 4, 0.0, 100.0);
      if (!ahead.empty()) {
        ++kinds;
        if (!(ahead[0] > 0.0) || !(ahead[1] > 0.0) || !(ahead[2] > 0.0) || !(ahead[3] > 0.0)) {
          es.fail("add_box_ahead", "must be [ahead_m, width_m, depth_m, height_m], all > 0");
        }
        // Placed where the robot is when the event fires (sim::SimRig); until then a placeholder.
        sim::WorldBox b = make_box(sc.start_x_m, sc.start_y_m, sc.start_x_m, sc.start_y_m, sc.floor_z_m,
                                   sc.floor_z_m + ahead[3], seed++, box_tex);
        b.appear_s = at;
        e.kind = sim::EventKind::kBoxAhead;
        e.box_index = static_cast<std::uint32_t>(sc.boxes.size());
        e.ahead_m = static_cast<float>(ahead[0]);
        e.width_m = static_cast<float>(ahead[1]);
        e.depth_m = static_cast<float>(ahead[2]);
        sc.boxes.push_back(b);
        sc.events.push_back(e);
      }
      const std::vector<double> push = es.numbers("push", 3, -kBig, kBig);
      if (!push.empty()) {
        ++kinds;
        e.kind = sim::EventKind::kPush;
        e.dx_m = static_cast<float>(push[0]);
        e.dy_m = static_cast<float>(push[1]);
        e.dyaw_rad = static_cast<float>(push[2] * kDeg);
        sc.events.push_back(e);
      }
      const double dropout = es.number("camera_dropout_s", 0.0, 0.01, 3600.0);
      if (dropout > 0.0) {
        ++kinds;
        e.kind = sim::EventKind::kCameraDropout;
        e.until_s = at + dropout;
        sc.events.push_back(e);
      }
      const double estop = es.number("estop_s", 0.0, 0.01, 3600.0);
      if (estop > 0.0) {
        ++kinds;
        e.kind = sim::EventKind::kEstop;
        e.until_s = at + estop;
        sc.events.push_back(e);
      }
      const std::vector<double> goal = es.numbers("goal", 2, -kBig, kBig);
      if (!goal.empty()) {
        ++kinds;
        e.kind = sim::EventKind::kGoal;
        e.x_m = static_cast<float>(goal[0]);
        e.y_m = static_cast<float>(goal[1]);
        sc.events.push_back(e);
      }
      if (kinds != 1) {
        throw ConfigFileError(describe_key(item) + ": an event needs exactly one of add_box, push, camera_dropout_s, estop_s, goal");
      }
      es.finish();
    }
  }
  top.finish();
  return sc;
}

std::string scenario_text(const std::string& name_or_path) {
  const bool looks_like_path = name_or_path.find('/') != std::string::npos ||
                               (name_or_path.size() > 5 && name_or_path.substr(name_or_path.size() - 5) == ".yaml");
  if (!looks_like_path) {
    if (const char* text = embedded_file("board/sim/scenarios/" + name_or_path + ".yaml")) return text;
    throw ConfigFileError("--scenario: no bundled scenario named '" + name_or_path + "'");
  }
  std::ifstream in(name_or_path);
  if (!in) throw ConfigFileError("--scenario: cannot read " + name_or_path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

sim::Scenario load_scenario(const std::string& name_or_path) {
  const bool looks_like_path = name_or_path.find('/') != std::string::npos ||
                               (name_or_path.size() > 5 && name_or_path.substr(name_or_path.size() - 5) == ".yaml");
  if (!looks_like_path) {
    const std::string repo_path = "board/sim/scenarios/" + name_or_path + ".yaml";
    if (const char* text = embedded_file(repo_path)) return parse_scenario(text, repo_path);
    std::string known;
    for (const std::string& n : embedded_scenarios()) known += (known.empty() ? "" : ", ") + n;
    throw ConfigFileError("--scenario: no bundled scenario named '" + name_or_path + "' (bundled: " + known + ")");
  }
  std::ifstream in(name_or_path);
  if (!in) throw ConfigFileError("--scenario: cannot read " + name_or_path);
  std::ostringstream s;
  s << in.rdbuf();
  return parse_scenario(s.str(), name_or_path);
}

}  // namespace stereonav::app
