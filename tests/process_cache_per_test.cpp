// Every test starts with an empty process-wide cache, so what one test rendered is never served
// to another when the whole binary runs in one process (ctest runs each test on its own).
#include <filmcomp/cache.h>

#include <gtest/gtest.h>

namespace {

class EmptyProcessCache : public ::testing::EmptyTestEventListener {
    void OnTestStart(const ::testing::TestInfo&) override { filmcomp::Cache::process()->clear(); }
};

const bool kRegistered = [] {
    ::testing::UnitTest::GetInstance()->listeners().Append(new EmptyProcessCache);
    return true;
}();

}  // namespace
