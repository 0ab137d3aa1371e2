#pragma once
// SuiteFixture: a fixture whose data is made once for the suite, and whose tests fail (not
// skip) when making it fails. GoogleTest skips every test of a suite whose SetUpTestSuite()
// failed, and ctest reports skipped tests as "not run", so a broken set-up (a `lapar synth`
// that crashed, a sample file missing) would otherwise let ./run test pass.
//
// Expected usage:
//   class Tips : public test::SuiteFixture<Tips> {
//    public:
//     static void SetUpSuite() {  // throws on trouble: no gtest assertions in here
//       const auto r = test::runLapar({"synth", ...});
//       test::require(r.exit_code == 0, "lapar synth: " + r.output);
//     }
//   };

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace lapar::test {

// Throws `what` unless `ok` (a gtest assertion in a suite's set-up would skip the suite).
inline void require(bool ok, const std::string& what) {
  if (!ok) throw std::runtime_error(what);
}

template <typename Derived>
class SuiteFixture : public ::testing::Test {
 public:
  static void SetUpTestSuite() {
    try {
      Derived::SetUpSuite();
    } catch (const std::exception& e) {
      setUpError() = e.what();
    }
  }

 protected:
  void SetUp() override {
    ASSERT_TRUE(setUpError().empty()) << "the suite's set-up failed: " << setUpError();
  }

 private:
  static std::string& setUpError() {
    static std::string error;
    return error;
  }
};

}  // namespace lapar::test
