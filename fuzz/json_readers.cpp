// Fuzz harness: the JSON readers of the files users write, each from the
// file's text as its CLI reads it:
//   problem        parse_json_text + parse_problem   (planner/src/problem_json.cpp)
//   demonstration  parse_json_text + parse_demonstration (common/src/demonstration.cpp)
//   target         parse_json_text + parse_target     (common/src/demonstration.cpp)
//   scene          Scene::parse                       (common/src/scene.cpp)
//   scenario       parse_scenario_text                (sim/src/scenario.cpp)
// Every input goes to all five (corpus: the real files of data/, so mutations
// of one kind of file reach the others' checks too).
// Invariant: a reader accepts its input or rejects it with its input error
// (exemplar::InputError, which the CLIs turn into exit 2 naming the field; the
// scenario reader's std::runtime_error "scenario 'PATH': FIELD: what"); any
// other exception (a nlohmann::json type or range error, std::length_error
// ...) is a crash here, as it would be exit 1 with no field named at the CLI.
// Hangs are libFuzzer's -timeout. A document a reader accepts is also checked
// for what the reader promises (finite numbers, a valid object).
#include "exemplar/common/demonstration.hpp"
#include "exemplar/common/input_error.hpp"
#include "exemplar/common/json_fields.hpp"
#include "exemplar/common/robot_description.hpp"
#include "exemplar/common/scene.hpp"
#include "exemplar/planner/problem_json.hpp"
#include "scenario.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#define FZ_CHECK(cond)                                                                   \
  do {                                                                                   \
    if (!(cond)) {                                                                       \
      std::fprintf(stderr, "%s:%d: invariant broken: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                      \
    }                                                                                    \
  } while (0)

// The readers' files also hold writers and users of the robot model that this
// harness does not call and does not link (the planner and the URDF reader):
// stand-ins that stop the run if ever reached.
namespace exemplar {
Eigen::VectorXd RobotDescription::home() const { std::abort(); }
int RobotDescription::joint_index(const std::string&) const { std::abort(); }
double region_length(const Object&, const std::vector<Interval>&) { std::abort(); }
}  // namespace exemplar

namespace {

[[noreturn]] void escaped(const char* reader, const char* what) {
  std::fprintf(stderr, "reader %s: an exception other than its input error escaped: %s\n", reader, what);
  std::abort();
}

void check_object(const exemplar::Object& o) {
  FZ_CHECK(o.vertices.size() >= 3 && o.com.allFinite() && std::isfinite(o.tumble_angle) && std::isfinite(o.ell));
  FZ_CHECK(o.pivot_index >= 0 && static_cast<size_t>(o.pivot_index) < o.vertices.size());
}

// Runs one reader: ok, or its input error; anything else aborts.
template <class F>
void reader(const char* name, F&& f) {
  try {
    f();
  } catch (const exemplar::InputError& e) {
    FZ_CHECK(!e.field().empty());
  } catch (const std::exception& e) {
    escaped(name, e.what());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace exemplar;
  const std::string text(reinterpret_cast<const char*>(data), size);
  Json doc;
  bool parsed = false;
  reader("json", [&] {
    doc = parse_json_text(text, "fuzz.json");
    parsed = true;
  });
  if (parsed) {
    reader("problem", [&] {
      std::vector<std::string> warnings;
      const Problem pb = parse_problem(doc, &warnings);
      check_object(pb.example);
      check_object(pb.target);
      FZ_CHECK(!pb.contacts.empty());
      for (const ContactSpec& c : pb.contacts)
        FZ_CHECK(c.edge >= 0 && static_cast<size_t>(c.edge) < pb.example.edge_count() && c.u >= 0 && c.u <= 1);
    });
    reader("demonstration", [&] {
      const Demonstration d = parse_demonstration(doc);
      check_object(d.object.shape);
      FZ_CHECK(d.t.size() >= 4 && d.t.size() == d.theta.size() && d.object.mass > 0 && d.object.depth > 0);
      for (const DemoContact& c : d.contacts)
        FZ_CHECK(c.edge >= 0 && static_cast<size_t>(c.edge) < d.object.shape.edge_count() && c.t_off > c.t_on);
    });
    reader("target", [&] {
      const Target t = parse_target(doc);
      check_object(t.object.shape);
      FZ_CHECK(t.object.mass > 0 && t.object.depth > 0);
    });
  }
  reader("scene", [&] {
    const Scene s = Scene::parse(text, "fuzz.json");
    FZ_CHECK(s.gravity > 0 && s.pivot.allFinite() && std::abs(s.plane_x.norm() - 1) < 1e-5);
  });
  try {
    const sim::Scenario s = sim::parse_scenario_text(text, "scenario 'fuzz.json'");
    FZ_CHECK(s.vision.rate > 0 && s.vision.rate <= 1000 && std::isfinite(s.push.time));
  } catch (const std::runtime_error& e) {
    FZ_CHECK(std::string(e.what()).rfind("scenario 'fuzz.json': ", 0) == 0);
  } catch (const std::exception& e) {
    escaped("scenario", e.what());
  }
  return 0;
}
