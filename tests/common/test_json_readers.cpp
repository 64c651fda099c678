// The JSON readers' text entry points reject what JSON's parser throws on, and
// a non-string "format", with their input error (cases found by fuzz/json_readers.cpp).
#include "exemplar/common/input_error.hpp"
#include "exemplar/common/json_fields.hpp"
#include "exemplar/common/scene.hpp"

#include <gtest/gtest.h>

namespace exemplar {
namespace {

TEST(JsonText, NumberOverflowIsAnInputErrorNamingTheFile) {
  try {
    parse_json_text("{\"mass\": 1e999}", "target.json");
    FAIL() << "1e999 was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "target.json");
    EXPECT_NE(e.message().find("not valid JSON"), std::string::npos) << e.message();
  }
}

TEST(JsonText, SyntaxErrorIsAnInputError) { EXPECT_THROW(parse_json_text("{\"a\": ", "f.json"), InputError); }

TEST(SceneText, FormatThatIsNotAStringIsAnInputError) {
  try {
    Scene::parse("{\"format\": 1, \"version\": 1}", "scene.json");
    FAIL() << "a numeric format was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "scene");
    EXPECT_NE(e.message().find("format"), std::string::npos) << e.message();
  }
}

TEST(SceneText, ShippedSceneParsesFromItsText) {
  const Scene s = Scene::load(EXEMPLAR_DATA "/scene.json");
  EXPECT_GT(s.gravity, 0);
}

}  // namespace
}  // namespace exemplar
