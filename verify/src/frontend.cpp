// verifyText / verifyFile: the CDL front end run leniently, its errors turned into diagnostics,
// then the checks (see verify.hpp).
#include <string>

#include "mforge/cdlgen/lexer.hpp"
#include "mforge/cdlgen/library.hpp"
#include "mforge/cdlgen/lower.hpp"
#include "mforge/cdlgen/parser.hpp"
#include "mforge/support/files.hpp"
#include "mforge/verify/verify.hpp"

namespace mforge::verify {
namespace {

bool startsWith(const std::string& s, std::string_view prefix) { return s.compare(0, prefix.size(), prefix) == 0; }

Diagnostic fromError(const char* code, const Error& e, const std::string& path) {
  Diagnostic d;
  d.code = code;
  d.severity = Severity::kError;
  d.where = e.where;
  if (d.where.file.empty()) d.where.file = path;
  d.message = e.message;
  return d;
}

// Loads the libraries for the mission's architecture into a symbol table ready to parse it.
Expected<cdl::SymbolTable> libraries(std::string_view text, const std::string& path, const VerifyRequest& request,
                                     std::vector<cdl::Warning>* warnings) {
  const cdl::BoundArch arch = cdl::findBoundArch(text);
  auto libs = cdl::loadLibraries(request.libraries, arch.name, warnings);
  if (!libs) return cdl::placeLibraryError(libs.error(), arch, path);
  cdl::SymbolTable symbols = std::move(libs.value());
  symbols.setArch("");
  symbols.setLibrary("mission");
  return symbols;
}

}  // namespace

Expected<VerifyResult> verifyText(std::string_view text, const std::string& path, const VerifyRequest& request) {
  VerifyResult result;
  result.recurrent = hasRecurrentAnnotation(text);
  std::vector<cdl::Warning> warnings;
  auto finish = [&]() -> Expected<VerifyResult> {
    for (const cdl::Warning& w : warnings)
      if (w.where.file == path) {
        Diagnostic d;
        d.code = "cdl-warning";
        d.severity = Severity::kWarning;
        d.where = w.where;
        d.message = w.message;
        result.diagnostics.push_back(std::move(d));
      }
    sortDiagnostics(result.diagnostics);
    return std::move(result);
  };

  auto symbols = libraries(text, path, request, &warnings);
  if (!symbols) {
    if (symbols.error().code == ErrorCode::kIo || symbols.error().code == ErrorCode::kInternal) return symbols.error();
    result.diagnostics.push_back(fromError("library-error", symbols.error(), path));
    return finish();
  }
  auto file = cdl::parseFile(text, path, *symbols, &warnings);
  std::optional<Error> name_error;
  if (!file) {
    const Error& e = file.error();
    bool unresolved = e.where.file == path &&
                      (startsWith(e.message, "unknown agent class") || startsWith(e.message, "undefined name"));
    if (!unresolved) {
      result.diagnostics.push_back(fromError(e.where.file == path ? "syntax-error" : "library-error", e, path));
      return finish();
    }
    // A name the libraries do not define: parse again without resolving names, so that lenient
    // lowering can keep unknown states and triggers and verify can report every one of them.
    name_error = e;
    warnings.clear();
    symbols = libraries(text, path, request, &warnings);
    if (!symbols) return symbols.error();
    cdl::ParseOptions po;
    po.resolve_names = false;
    file = cdl::parseFile(text, path, *symbols, &warnings, po);
    if (!file) {
      result.diagnostics.push_back(fromError("unknown-name", *name_error, path));
      return finish();
    }
  }
  cdl::LowerOptions lo;
  lo.lenient = true;
  auto mission = cdl::lowerMission(*file, *symbols, &warnings, lo);
  if (!mission) {
    if (name_error) result.diagnostics.push_back(fromError("unknown-name", *name_error, path));
    else result.diagnostics.push_back(fromError("invalid-mission", mission.error(), path));
    return finish();
  }
  auto catalog = std::make_shared<Catalog>(Catalog::fromSymbols(*symbols));
  VerifyOptions vo;
  vo.recurrent = request.recurrent || result.recurrent;
  vo.world = request.world;
  vo.catalog = catalog.get();
  vo.source = text;
  vo.file = path;
  result.diagnostics = verify(mission.value(), vo);
  if (name_error) {
    // The unknown name was somewhere the checks do not look (a coordinator member, a robot list):
    // report the parser's message.
    bool covered = false;
    for (const Diagnostic& d : result.diagnostics)
      covered |= (d.code == "unknown-assemblage" || d.code == "unknown-trigger") && d.where.line == name_error->where.line;
    if (!covered) result.diagnostics.push_back(fromError("unknown-name", *name_error, path));
  }
  result.mission = std::move(mission.value());
  result.catalog = std::move(catalog);
  return finish();
}

Expected<VerifyResult> verifyFile(const std::string& path, const VerifyRequest& request) {
  auto text = readFile(path, std::size_t{64} << 20);
  if (!text) return text.error();
  return verifyText(text.value(), path, request);
}

}  // namespace mforge::verify
