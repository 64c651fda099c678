// Scenario files: every key read, defaults when absent, and strict errors
// naming the field (an unknown key is a typo, not a silent nominal run).
#include "scenario.hpp"

#include <gtest/gtest.h>

namespace exemplar::sim {
namespace {

using nlohmann::json;

json base() { return {{"format", "exemplar-sim-scenario"}, {"version", 1}}; }

std::string error_of(const json& doc) {
  try {
    parse_scenario(doc, "s");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, DefaultsAreTheNominalCase) {
  const Scenario s = parse_scenario(base());
  EXPECT_EQ(s.box.along, 0);
  EXPECT_FALSE(s.box_mass);
  EXPECT_FALSE(s.mu_hand_box);
  EXPECT_DOUBLE_EQ(s.vision.rate, 60);
  EXPECT_DOUBLE_EQ(s.vision.latency, 0.020);
  EXPECT_FALSE(s.push.enabled);
  EXPECT_TRUE(s.arms_with_box);
  EXPECT_EQ(s.seed, 1u);
}

TEST(Scenario, EveryKeyIsRead) {
  json d = base();
  d["box"] = {{"offset_along", 0.02}, {"offset_across", -0.01}, {"yaw", 0.1}, {"theta", 0.2}, {"mass", 4.0}};
  d["friction"] = {{"hand_box", 0.4}, {"box_table", 2.0}};
  d["vision"] = {{"rate", 30}, {"latency", 0.05}, {"position_noise", 0.003}, {"angle_noise", 0.02}};
  d["encoders"] = {{"position_resolution", 1e-4}, {"velocity_resolution", 0.01}};
  d["push"] = {{"force", {1, 2, 3}}, {"point", {0.1, 0.2}}, {"lateral", 0.05}, {"time", 1.5}, {"duration", 0.3}};
  d["contacts"] = {{"arms_with_box", false}};
  d["seed"] = 77;
  const Scenario s = parse_scenario(d);
  EXPECT_DOUBLE_EQ(s.box.along, 0.02);
  EXPECT_DOUBLE_EQ(s.box.across, -0.01);
  EXPECT_DOUBLE_EQ(s.box.yaw, 0.1);
  EXPECT_DOUBLE_EQ(s.box.theta, 0.2);
  EXPECT_DOUBLE_EQ(*s.box_mass, 4.0);
  EXPECT_DOUBLE_EQ(*s.mu_hand_box, 0.4);
  EXPECT_DOUBLE_EQ(*s.mu_box_table, 2.0);
  EXPECT_DOUBLE_EQ(s.vision.rate, 30);
  EXPECT_DOUBLE_EQ(s.vision.latency, 0.05);
  EXPECT_DOUBLE_EQ(s.vision.position_noise, 0.003);
  EXPECT_DOUBLE_EQ(s.vision.angle_noise, 0.02);
  EXPECT_DOUBLE_EQ(s.encoders.position_resolution, 1e-4);
  EXPECT_DOUBLE_EQ(s.encoders.velocity_resolution, 0.01);
  EXPECT_TRUE(s.push.enabled);
  EXPECT_TRUE(s.push.force.isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE(s.push.point.isApprox(Eigen::Vector2d(0.1, 0.2)));
  EXPECT_DOUBLE_EQ(s.push.lateral, 0.05);
  EXPECT_DOUBLE_EQ(s.push.time, 1.5);
  EXPECT_DOUBLE_EQ(s.push.duration, 0.3);
  EXPECT_FALSE(s.arms_with_box);
  EXPECT_EQ(s.seed, 77u);
}

TEST(Scenario, ErrorsNameTheField) {
  json d = base();
  d["box"] = {{"ofset_along", 0.02}};
  EXPECT_EQ(error_of(d), "s: box.ofset_along: unknown key");
  d = base();
  d["vision"] = {{"latency", -1}};
  EXPECT_NE(error_of(d).find("vision.latency: must be >= 0"), std::string::npos);
  d = base();
  d["push"] = {{"force", {1, 2}}, {"point", {0, 0}}, {"time", 0}};
  EXPECT_NE(error_of(d).find("push.force: must be an array of 3 numbers"), std::string::npos);
  d = base();
  d["push"] = {{"force", {1, 2, 3}}};
  EXPECT_NE(error_of(d).find("push.point: missing"), std::string::npos);
  d = base();
  d["format"] = "exemplar-scene";
  EXPECT_NE(error_of(d).find("format"), std::string::npos);
  d = base();
  d["seed"] = -3;
  EXPECT_NE(error_of(d).find("seed"), std::string::npos);
  EXPECT_THROW(load_scenario("/nonexistent/scenario.json"), std::runtime_error);
}

}  // namespace
}  // namespace exemplar::sim

namespace exemplar::sim {
namespace {

// Found by fuzz/json_readers.cpp: these threw nlohmann's type_error / out_of_range, not the reader's error.
TEST(Scenario, TextErrorsNameTheFileAndField) {
  const auto text_error = [](const std::string& text) {
    try {
      parse_scenario_text(text, "scenario 'x.json'");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(text_error("{\"format\": 1, \"version\": 1}").rfind("scenario 'x.json': format: ", 0), 0u);
  EXPECT_EQ(text_error("{\"format\": \"exemplar-sim-scenario\", \"version\": 1, \"seed\": 1e999}")
                .rfind("scenario 'x.json': not valid JSON", 0), 0u);
}

TEST(Scenario, ShippedScenariosAllParse) {
  int n = 0;
  for (const char* name : {"nominal", "box-misplaced", "pushed", "poor-vision", "slippery", "heavier-box", "arms-pass-through"}) {
    const Scenario s = load_scenario(std::string(EXEMPLAR_SIM_SCENARIOS "/") + name + ".json");
    EXPECT_FALSE(s.description.empty()) << name;
    ++n;
  }
  EXPECT_EQ(n, 7);
}

}  // namespace
}  // namespace exemplar::sim
