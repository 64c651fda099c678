// The plan-table conformance corpus (tests/data/plan-conformance/, docs/plan-format.md
// "Conformance corpus") through the C++ reader in process: every file of reasons.txt
// gives exactly its reason for the shipped robot (identity and joint count), as
// `exemplar-plan inspect --robot` does. tests/python/test_plan_conformance.py runs the
// same files through all three readers.
#include "exemplar/common/plan_table.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

using namespace exemplar;

TEST(PlanConformance, EveryCorpusFileGivesItsReason) {
  const std::string dir = EXEMPLAR_TESTS_DATA "/plan-conformance";
  const uint32_t identity = file_crc32(EXEMPLAR_DATA "/robot/humanoid.urdf");
  std::ifstream list(dir + "/reasons.txt");
  ASSERT_TRUE(list) << dir << "/reasons.txt: cannot open";
  std::string line;
  int files = 0;
  while (std::getline(list, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string name, want;
    ASSERT_TRUE(fields >> name >> want) << "reasons.txt: bad line '" << line << "'";
    const PlanCheck got = check_plan(read_plan_file(dir + "/" + name), identity, 17);
    EXPECT_EQ(plan_reason_name(got.reason), want) << name << ": " << got.message;
    ++files;
  }
  EXPECT_GE(files, 100);
}
