// The conformance suite (conformance/suite.h) as tests: every shader has an entry; every entry's
// generated cases pass on this device (the cases `stepmap conformance` runs); case files round
// trip and refuse damage; a kept case replays to the same result; and the installed command
// fails a deliberately broken kernel (test-only SPIR-V, tests/shaders/make_broken_spirv.sh) and
// replays its kept failure to the same figures.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "cli.h"
#include "prng.h"
#include "stepmap/conformance/case_file.h"
#include "stepmap/conformance/suite.h"
#include "temp_dir.h"
#include "vulkan_fixture.h"

namespace stepmap {
namespace {

namespace fs = std::filesystem;

TEST(ConformanceSuite, EveryShaderHasAnEntryAndEveryEntryAShader) {
  std::set<std::string> shaders;
  for (const auto& f : fs::directory_iterator(STEPMAP_SHADER_DIR))
    if (f.path().extension() == ".comp") shaders.insert(f.path().stem().string());
  ASSERT_GE(shaders.size(), 8u);
  for (const std::string& s : shaders)
    EXPECT_NE(conformance::find_kernel(s), nullptr) << "shaders/" << s << ".comp has no entry";
  for (const auto& e : conformance::kernel_entries()) {
    EXPECT_TRUE(shaders.count(std::string(e.name))) << e.name << " names no shader";
    EXPECT_FALSE(e.tolerance.empty()) << e.name;
  }
}

TEST(ConformanceSuite, CaseSeedsDifferByKernelAndIndex) {
  std::set<std::uint64_t> seeds;
  for (const auto& e : conformance::kernel_entries())
    for (std::uint32_t i = 0; i < 50; ++i) seeds.insert(conformance::case_seed(7, e.name, i));
  EXPECT_EQ(seeds.size(), 50 * conformance::kernel_entries().size());
  // Another run's seed draws other cases.
  EXPECT_NE(conformance::case_seed(7, "warp_ground", 3),
            conformance::case_seed(8, "warp_ground", 3));
}

TEST(ConformanceSuite, CaseFilesRoundTripAndRefuseDamage) {
  conformance::CaseFile c;
  c.kernel = "merge_heights";
  c.seed = 0xFFFFFFFFFFFFFFFFull;
  c.numbers["grid"] = {-1.25, 0.1 + 0.2, 1e-300, 17, 3};
  c.numbers["empty"] = {};
  c.put("input.points", std::vector<float>{1.5f, -0.0f, 3e38f});
  c.put("actual.counts", std::vector<std::uint32_t>{});
  const std::string bytes = conformance::encode_case_file(c);
  auto back = conformance::decode_case_file(bytes);
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_EQ(back->kernel, c.kernel);
  EXPECT_EQ(back->seed, c.seed);
  EXPECT_EQ(back->numbers, c.numbers);  // %.17g round-trips doubles exactly
  EXPECT_EQ(back->blobs, c.blobs);

  // Truncated data, trailing bytes, a size past the end, a bad magic, an unknown line.
  const auto refuses = [](const std::string& text, const std::string& words) {
    auto r = conformance::decode_case_file(text);
    ASSERT_FALSE(r.ok()) << "accepted: " << text.substr(0, 60);
    EXPECT_NE(r.message().find(words), std::string::npos) << r.message();
  };
  refuses(bytes.substr(0, bytes.size() - 1), "claims");
  refuses(bytes + "x", "follow the last array");
  refuses("stepmap-conformance-case 1\nkernel k\nblob a 99999999999999\ndata\n", "claims");
  refuses("stepmap-conformance-case 2\n", "does not begin");
  refuses("stepmap-conformance-case 1\nkernel k\nfrobnicate\ndata\n", "not understood");
  refuses("stepmap-conformance-case 1\nkernel k\nnumber a 3 1 2\ndata\n", "count");
  refuses("stepmap-conformance-case 1\nkernel k\nnumber a 1 x\ndata\n", "not a number");
  refuses("stepmap-conformance-case 1\nkernel k\n", "does not end");
  refuses("stepmap-conformance-case 1\ndata\n", "no 'kernel'");
}

class ConformanceKernels : public test::VulkanTest,
                           public ::testing::WithParamInterface<std::string> {};

// The suite's generated cases on this device, with validation on (the fixture fails a test on
// any validation error): the same cases as `stepmap conformance --seed S --cases 3`.
TEST_P(ConformanceKernels, GeneratedCasesPass) {
  const auto* entry = conformance::find_kernel(GetParam());
  ASSERT_NE(entry, nullptr);
  for (std::uint64_t seed : test::test_seeds({1})) {
    const auto s = conformance::run_cases(ctx(), *entry, 3, seed, {});
    const auto* m = s.worst.worst();
    std::printf("%s seed %llu: %u cases, %u failed; worst %s %g / %g (case seed %llu, %s)\n",
                s.kernel.c_str(), static_cast<unsigned long long>(seed), s.cases, s.failed,
                m ? m->name.c_str() : "-", m ? m->value : 0.0, m ? m->limit : 0.0,
                static_cast<unsigned long long>(s.worst.seed), s.worst.description.c_str());
    EXPECT_TRUE(s.pass()) << "replay: stepmap conformance --kernel " << s.kernel << " --seed "
                          << seed << (s.worst.error.empty() ? "" : "; " + s.worst.error);
  }
}

// A kept case, replayed, gives the same measures and the same output.
TEST_P(ConformanceKernels, KeptCaseReplaysToTheSameResult) {
  const auto* entry = conformance::find_kernel(GetParam());
  ASSERT_NE(entry, nullptr);
  conformance::RunOptions keep;
  keep.keep = true;
  const auto first = entry->generated(ctx(), conformance::case_seed(5, entry->name, 0), keep);
  ASSERT_TRUE(first.file.has_value()) << first.error;
  auto file = conformance::decode_case_file(conformance::encode_case_file(*first.file));
  ASSERT_TRUE(file.ok()) << file.message();
  const auto again = entry->replay(ctx(), *file, keep);
  ASSERT_TRUE(again.error.empty()) << again.error;
  ASSERT_EQ(again.measures.size(), first.measures.size());
  for (std::size_t i = 0; i < first.measures.size(); ++i) {
    EXPECT_EQ(again.measures[i].name, first.measures[i].name);
    EXPECT_EQ(again.measures[i].value, first.measures[i].value) << first.measures[i].name;
  }
  ASSERT_TRUE(again.file.has_value());
  for (const auto& [name, bytes] : first.file->blobs) {
    const auto it = again.file->blobs.find(name);
    ASSERT_NE(it, again.file->blobs.end()) << name;
    EXPECT_TRUE(it->second == bytes) << name << " differs on replay";
  }
}

std::vector<std::string> kernel_names() {
  std::vector<std::string> names;
  for (const auto& e : conformance::kernel_entries()) names.emplace_back(e.name);
  return names;
}

INSTANTIATE_TEST_SUITE_P(Kernels, ConformanceKernels, ::testing::ValuesIn(kernel_names()),
                         [](const auto& param_info) { return param_info.param; });

// The words of the line of `out` that begins with `kernel` (the command's line for it); empty
// when there is none.
std::vector<std::string> kernel_line(const std::string& out, const std::string& kernel) {
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    std::vector<std::string> w{std::istream_iterator<std::string>(words), {}};
    if (!w.empty() && w[0] == kernel) return w;
  }
  return {};
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

// The command with validation on: every kernel passes and the JSON says so, with the device.
TEST(ConformanceCli, PassesWithValidationAndWritesItsJson) {
  test::TempDir dir("conformance_cli");
  const auto [code, out] =
      test::run_stepmap("conformance --validate --cases 1 --seed 3 --json " + dir / "report.json");
  if (code == 3 && !test::vulkan_required()) GTEST_SKIP() << "SKIPPED (no Vulkan device): " << out;
  ASSERT_EQ(code, 0) << out;
  for (const auto& e : conformance::kernel_entries()) {
    // kernel, cases, failed, worst / limit, seed, measure..., pass
    const auto w = kernel_line(out, std::string(e.name));
    ASSERT_GE(w.size(), 7u) << e.name << " line missing:\n" << out;
    EXPECT_EQ(w[2], "0") << e.name;
    EXPECT_EQ(w.back(), "pass") << e.name;
  }
  const auto j = nlohmann::json::parse(slurp(dir / "report.json"));
  EXPECT_EQ(j["schema"], 1);
  EXPECT_TRUE(j["pass"].get<bool>());
  EXPECT_TRUE(j["validation"]["on"].get<bool>());
  EXPECT_TRUE(j["validation"]["clean"].get<bool>());
  EXPECT_FALSE(j["device"]["name"].get<std::string>().empty());
  EXPECT_FALSE(j["device"]["vulkan_api"].get<std::string>().empty());
  EXPECT_EQ(j["kernels"].size(), conformance::kernel_entries().size());
  // One generated case each, and the recorded cases of the repository's simulator frames
  // (conformance/cases/) for the kernels that have them.
  std::size_t recorded = 0;
  for (const auto& k : j["kernels"]) {
    EXPECT_EQ(k["cases"].get<int>(), 1 + k["recorded_cases"].get<int>()) << k["name"];
    EXPECT_FALSE(k["worst"]["measures"].empty());
    recorded += k["recorded_cases"].get<std::size_t>();
  }
  EXPECT_EQ(recorded, 5u);
}

TEST(ConformanceCli, UsageErrors) {
  for (const std::string args : {"--cases 0", "--kernel frobnicate", "--spirv merge_heights",
                                 "--spirv nope=/dev/null", "--replay /nonexistent.case"}) {
    const auto [code, out] = test::run_stepmap("conformance " + args);
    EXPECT_EQ(code, 2) << args << ":\n" << out;
  }
}

// A deliberately broken kernel fails; its kept case replays to the same figures with the same
// SPIR-V, and passes with the built-in shader.
TEST(ConformanceCli, BrokenKernelFailsAndItsKeptFailureReplays) {
  test::TempDir dir("conformance_broken");
  const std::string spirv = std::string(" --spirv merge_heights=") + STEPMAP_BROKEN_SPIRV;
  const auto [code, out] = test::run_stepmap("conformance --kernel merge_heights --cases 2" +
                                             spirv + " --keep-failures " + dir.path.string());
  if (code == 3 && !test::vulkan_required()) GTEST_SKIP() << "SKIPPED (no Vulkan device): " << out;
  ASSERT_EQ(code, 1) << out;
  EXPECT_NE(out.find("FAIL"), std::string::npos) << out;
  std::vector<fs::path> kept;
  for (const auto& f : fs::directory_iterator(dir.path)) kept.push_back(f.path());
  ASSERT_EQ(kept.size(), 3u) << out;  // two generated cases and the recorded one
  const auto w = kernel_line(out, "merge_heights");
  ASSERT_GE(w.size(), 8u) << out;
  EXPECT_EQ(w[1], "3") << out;  // cases
  EXPECT_EQ(w[2], "3") << out;  // all failed
  EXPECT_NE(w[3], "0") << out;  // the worst case's cells off ...
  EXPECT_EQ(w[5], "0") << out;  // ... against a limit of 0
  EXPECT_EQ(w.back(), "FAIL") << out;
  EXPECT_NE(std::find(w.begin(), w.end(), "count"), w.end()) << out;
  const auto [again_code, again] =
      test::run_stepmap("conformance --replay " + kept[0].string() + spirv);
  EXPECT_EQ(again_code, 1) << again;
  EXPECT_NE(again.find("equals the one kept"), std::string::npos) << again;
  EXPECT_NE(again.find("figures equal those kept"), std::string::npos) << again;
  const auto [good_code, good] = test::run_stepmap("conformance --replay " + kept[0].string());
  EXPECT_EQ(good_code, 0) << good;
  EXPECT_NE(good.find("differs from the one kept"), std::string::npos) << good;
}

}  // namespace
}  // namespace stepmap
