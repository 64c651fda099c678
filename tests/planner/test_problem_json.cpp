// PROBLEM.json parsing: defaults, point projection, and one named field per error.
#include "exemplar/planner/problem_json.hpp"

#include <gtest/gtest.h>

using namespace exemplar;

namespace {

Json base() {
  return Json::parse(R"({"example": {"object": {"vertices": [[0,0],[0.32,0],[0.32,0.44],[0,0.44]]},
      "contacts": [{"name": "push", "edge": 1, "u": 0.8}, {"name": "press", "point": [0.24, 0.4405]}]},
      "target": {"vertices": [[0,0],[0.3,0],[0.3,0.52],[0,0.52]], "com": [0.15, 0.26]}})");
}

std::string error_field(const Json& j) {
  try {
    parse_problem(j);
  } catch (const InputError& e) {
    return e.field();
  }
  return "accepted";
}

}  // namespace

TEST(ProblemJson, DefaultsAndPointProjection) {
  const Problem pb = parse_problem(base());
  EXPECT_EQ(pb.mu_hand, 0.5);
  EXPECT_EQ(pb.mu_ground, 6.0);
  EXPECT_EQ(pb.beta, 0.5);
  EXPECT_TRUE(pb.ground);
  EXPECT_EQ(pb.contacts[1].edge, 2);
  EXPECT_NEAR(pb.contacts[1].u, 0.25, 1e-12);
  EXPECT_NEAR(pb.example.com.y(), 0.22, 1e-12);
}

TEST(ProblemJson, ErrorsNameTheField) {
  Json j = base();
  j["mu_hand"] = -0.1;
  EXPECT_EQ(error_field(j), "mu_hand");
  j = base();
  j["beta"] = 1.5;
  EXPECT_EQ(error_field(j), "beta");
  j = base();
  j["ground"] = "yes";
  EXPECT_EQ(error_field(j), "ground");
  j = base();
  j["example"]["contacts"][0]["u"] = "high";
  EXPECT_EQ(error_field(j), "example.contacts[0].u");
  j = base();
  j["example"]["contacts"][0]["edge"] = 9;
  EXPECT_EQ(error_field(j), "example.contacts[0].edge");
  j = base();
  j["example"]["contacts"][1]["point"] = {0.24, 0.45};
  EXPECT_EQ(error_field(j), "example.contacts[1].point");
  j = base();
  j["target"]["vertices"] = {{0, 0}, {0, 1}, {1, 1}, {1, 0}};
  EXPECT_EQ(error_field(j), "target.vertices");
  j = base();
  j["target"]["com"] = {2, 2};
  EXPECT_EQ(error_field(j), "target.com");
  j = base();
  j.erase("target");
  EXPECT_EQ(error_field(j), "target");
  j = base();
  j["example"]["object"]["vertices"][2] = {0.32, "x"};
  EXPECT_EQ(error_field(j), "example.object.vertices[2][1]");
}
