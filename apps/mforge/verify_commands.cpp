// mforge verify: static checks of a CDL mission (docs/verify.md). Diagnostics as text, JSON or
// SARIF on stdout; exit 1 when any is an error (warnings do not fail), 3 only when a file cannot
// be read. --fix -o OUT.cdl applies the safe fix-its and writes the result.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli.hpp"
#include "mforge/verify/verify.hpp"

#if defined(__linux__) && defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#endif

namespace mforge::cli {

// The CDL front end of a large mission (docs/benchmarks/verify.md: 1000 states, 417 kB) touches
// ~20 MB of fresh heap: tokens, the syntax tree and its copy in the symbol table, the Mission IR.
// In a short-lived process each first touch of a 4 kB page is a page fault, and on a VM those cost
// more than the parsing itself. So, once per process: let the heap grow in one large step and ask
// for transparent huge pages on it (what GLIBC_TUNABLES=glibc.malloc.hugetlb=1 does), making the
// faults 2 MB each. Large blocks come from that heap too instead of separate mmaps, and freed memory
// stays in it for reuse. Only the address space grows; no memory is touched in advance. A no-op
// outside Linux/glibc, and when the kernel has THP disabled (madvise just fails).
void preferHugePageHeap() {
#if defined(__linux__) && defined(__GLIBC__)
  static bool done = false;
  if (done) return;
  done = true;
  constexpr std::size_t kHuge = std::size_t{2} << 20;
  constexpr std::size_t kPad = std::size_t{64} << 20;
  mallopt(M_MMAP_THRESHOLD, 256 << 20);  // large vectors from the (huge-page) heap, too
  mallopt(M_TRIM_THRESHOLD, 512 << 20);  // keep freed memory for reuse rather than shrinking the heap
  mallopt(M_TOP_PAD, static_cast<int>(kPad));
  auto* old_top = static_cast<char*>(sbrk(0));
  // Grows the heap by kHuge + kPad. Through a volatile pointer: the compiler may drop an unused
  // malloc/free pair.
  void* volatile probe = std::malloc(kHuge);
  auto* new_top = static_cast<char*>(sbrk(0));
  std::free(probe);
  if (old_top == reinterpret_cast<char*>(-1) || new_top == reinterpret_cast<char*>(-1) || new_top <= old_top)
    return;
  auto lo = (reinterpret_cast<std::uintptr_t>(old_top) + kHuge - 1) & ~(kHuge - 1);
  auto hi = reinterpret_cast<std::uintptr_t>(new_top) & ~(kHuge - 1);
  if (hi > lo) (void)madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
#endif
}

namespace {

struct VerifyArgs {
  std::string file;
  std::vector<std::string> libs;
  std::string world;
  std::string format = "text";
  bool json = false;
  bool fix = false;
  bool recurrent = false;
  std::string out;
};

void print(const std::vector<verify::Diagnostic>& diags, const std::string& format,
           const nlohmann::ordered_json& extra) {
  if (format == "json") {
    nlohmann::ordered_json j = verify::renderJson(diags);
    for (auto it = extra.begin(); it != extra.end(); ++it) j[it.key()] = it.value();
    printJson(j);
  } else if (format == "sarif") {
    printJson(verify::renderSarif(diags));
  } else {
    std::string text = verify::renderText(diags);
    std::fwrite(text.data(), 1, text.size(), stdout);
  }
}

int runVerify(const VerifyArgs& a) {
  preferHugePageHeap();
  std::string format = a.json ? "json" : a.format;
  if (a.fix != !a.out.empty())
    return fail(Error{ErrorCode::kUsage, "--fix and -o go together: --fix -o OUT.cdl", {}});
  verify::VerifyRequest req;
  req.libraries = cdlLibraries(a.libs);
  req.recurrent = a.recurrent;
  std::optional<sim::World> world;
  if (!a.world.empty()) {
    auto w = loadWorld(a.world);
    if (!w) return fail(w.error());
    world = std::move(w.value());
    req.world = &*world;
  }
  auto result = verify::verifyFile(a.file, req);
  if (!result) return fail(result.error());
  verify::Counts counts = verify::count(result->diagnostics);
  nlohmann::ordered_json extra = nlohmann::ordered_json::object();
  if (a.fix) {
    if (!result->mission) {
      print(result->diagnostics, format, extra);
      std::fprintf(stderr, "%s: the mission could not be lowered; nothing fixed, %s not written\n", a.file.c_str(),
                   a.out.c_str());
      return kExitNegative;
    }
    runtime::Mission fixed = *result->mission;
    std::vector<std::string> changes = verify::applyFixes(fixed, result->diagnostics);
    std::string text = verify::writeFixedCdl(fixed, result->recurrent,
                                             std::filesystem::path(a.out).filename().string());
    auto w = writeArtifact(a.out, text, {a.file});
    if (!w) return fail(w.error());
    for (const std::string& c : changes) std::fprintf(stderr, "fixed: %s\n", c.c_str());
    std::fprintf(stderr, "%s: %zu change(s) written\n", a.out.c_str(), changes.size());
    // What remains is what the written file still has: verify it.
    auto again = verify::verifyText(text, a.out, req);
    if (!again) return fail(again.error());
    verify::Counts left = verify::count(again->diagnostics);
    extra["fixed"] = changes;
    extra["output"] = a.out;
    extra["remaining"] = verify::renderJson(again->diagnostics);
    print(result->diagnostics, format, extra);
    if (format == "text" && !again->diagnostics.empty()) {
      std::fprintf(stderr, "remaining in %s:\n", a.out.c_str());
      std::string t = verify::renderText(again->diagnostics);
      std::fwrite(t.data(), 1, t.size(), stderr);
    }
    return left.errors > 0 ? kExitNegative : kExitOk;
  }
  print(result->diagnostics, format, extra);
  return counts.errors > 0 ? kExitNegative : kExitOk;
}

}  // namespace

void registerVerifyCommands(CLI::App& app, Dispatcher& dispatcher) {
  auto args = std::make_shared<VerifyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "verify", "Check a CDL mission: diagnostics with codes and fix-its (exit 1 on any error)");
  cmd->add_option("MISSION", args->file, "Mission .cdl file")->required();
  cmd->add_option("--lib", args->libs,
                  "Directory of CDL libraries replacing the built-in library; repeatable. "
                  "Default: $MFORGE_CDL_LIB if set.");
  cmd->add_option("--world", args->world, "MissionLab overlay (.ovl): check goals against its area, obstacles, walls");
  cmd->add_option("--format", args->format, "Output format")->check(CLI::IsMember({"text", "json", "sarif"}));
  cmd->add_flag("--json", args->json, "Same as --format json");
  cmd->add_flag("--recurrent", args->recurrent,
                "Treat the mission as recurrent (no trap-cycle warnings), like the `// mforge: recurrent` comment");
  cmd->add_flag("--fix", args->fix, "Apply the safe fix-its and write the result to -o");
  cmd->add_option("-o,--output", args->out, "Output .cdl for --fix (never one of the inputs)");
  dispatcher.bind(cmd, [args] { return runVerify(*args); });
}

}  // namespace mforge::cli
