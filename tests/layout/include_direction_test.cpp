// The include-direction check on small trees written for each test: it passes an include down
// the order and fails, naming the file, the include and the rule, on one that runs against it.
#include "include_direction.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>

namespace nanoservo::layout {
namespace {

namespace fs = std::filesystem;

class IncludeDirection : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::path(::testing::TempDir()) /
            ("include_direction_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  void write(const std::string& file, const std::string& text) {
    fs::create_directories((root_ / file).parent_path());
    std::ofstream(root_ / file) << text;
  }

  CheckResult check() { return check_include_direction(root_, components_); }

  fs::path root_;
  // base <- numeric <- app, with app's include root holding nanoservo/app/*.hpp.
  std::vector<Component> components_ = parse_components(
      "base|firmware/base|\n"
      "numeric|firmware/numeric|base\n"
      "app|firmware/app|numeric\n"
      "tests|tests|app\n");
};

TEST_F(IncludeDirection, IncludesDownTheOrderPass) {
  write("firmware/base/include/nanoservo/base/bits.hpp", "#pragma once\n");
  write("firmware/numeric/include/nanoservo/numeric/kernel.hpp",
        "#include \"nanoservo/base/bits.hpp\"\n#include <cstdint>\n");
  write("firmware/app/include/nanoservo/app/app.hpp",
        "#include \"nanoservo/numeric/kernel.hpp\"\n");
  write("tests/app_test.cpp", "#include \"nanoservo/app/app.hpp\"\n#include \"gtest/gtest.h\"\n");
  const CheckResult r = check();
  EXPECT_EQ(r.files, 4U);
  EXPECT_EQ(r.includes, 3U);  // gtest and <cstdint> are outside the tree
  EXPECT_TRUE(r.violations.empty());
}

TEST_F(IncludeDirection, BackIncludeFailsNamingFileIncludeAndRule) {
  write("firmware/base/include/nanoservo/base/bits.hpp", "#pragma once\n");
  write("firmware/numeric/include/nanoservo/numeric/kernel.hpp",
        "#pragma once\n#include \"nanoservo/base/bits.hpp\"\n#include \"nanoservo/app/app.hpp\"\n");
  write("firmware/app/include/nanoservo/app/app.hpp", "#pragma once\n");
  const CheckResult r = check();
  ASSERT_EQ(r.violations.size(), 1U);
  const Violation& v = r.violations.front();
  EXPECT_EQ(v.file, "firmware/numeric/include/nanoservo/numeric/kernel.hpp");
  EXPECT_EQ(v.line, 3);
  EXPECT_EQ(v.include, "nanoservo/app/app.hpp");
  EXPECT_NE(v.message.find("component 'app', which 'numeric' does not depend on"),
            std::string::npos)
      << v.message;
  EXPECT_NE(v.message.find("may include from: base, numeric"), std::string::npos) << v.message;
}

TEST_F(IncludeDirection, IndirectDependenciesAreBelowToo) {
  write("firmware/base/include/nanoservo/base/bits.hpp", "#pragma once\n");
  write("firmware/app/include/nanoservo/app/app.hpp", "#include \"nanoservo/base/bits.hpp\"\n");
  EXPECT_TRUE(check().violations.empty());
}

TEST_F(IncludeDirection, AQuotedIncludeBesideTheFileIsThatFile) {
  // "kernel.hpp" beside the test is the test's own; the numeric one of the same name is not
  // what it names, so no rule applies to it.
  write("firmware/numeric/include/nanoservo/numeric/kernel.hpp", "#pragma once\n");
  write("firmware/base/include/nanoservo/base/bits.hpp", "#include \"kernel.hpp\"\n");
  write("firmware/base/include/nanoservo/base/kernel.hpp", "#pragma once\n");
  EXPECT_TRUE(check().violations.empty());
  fs::remove(root_ / "firmware/base/include/nanoservo/base/kernel.hpp");
  EXPECT_EQ(check().violations.size(), 1U);  // now it reaches numeric's, above base
}

TEST_F(IncludeDirection, AFileOfNoComponentIsReported) {
  write("firmware/stray/thing.hpp", "#pragma once\n");
  write("firmware/base/include/nanoservo/base/bits.hpp", "#pragma once\n");
  components_ = parse_components("base|firmware/base|\nother|firmware/other|base\n");
  const CheckResult r = check();
  ASSERT_EQ(r.violations.size(), 1U);
  EXPECT_NE(r.violations.front().message.find("firmware/stray/thing.hpp: belongs to no component"),
            std::string::npos);
}

TEST(IncludeDirectionComponents, AnUndeclaredDependencyIsRefusedByName) {
  EXPECT_THROW(
      {
        try {
          parse_components("base|firmware/base|\napp|firmware/app|numeric\n");
        } catch (const std::runtime_error& e) {
          EXPECT_STREQ(e.what(),
                       "components line 2: 'app' depends on 'numeric', which is not declared "
                       "before it");
          throw;
        }
      },
      std::runtime_error);
}

}  // namespace
}  // namespace nanoservo::layout
