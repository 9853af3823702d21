// A minimal MissionLab overlay reader for the verifier's goal checks: see world.hpp.
#include <cctype>
#include <optional>
#include <string>

#include "mforge/runtime/mission.hpp"
#include "mforge/support/files.hpp"
#include "mforge/verify/world.hpp"

namespace mforge::verify {
namespace {

struct Token {
  std::string text;
  int col = 0;
  bool quoted = false;
};

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::optional<double> number(const Token& t) {
  double v = 0.0;
  if (t.quoted || !runtime::detail::parseNumber(t.text, v)) return std::nullopt;
  return v;
}

// Splits one line into tokens; `--` outside quotes starts a comment.
std::vector<Token> tokenize(std::string_view line, const std::string& path, int line_no) {
  std::vector<Token> out;
  std::size_t i = 0;
  while (i < line.size()) {
    char c = line[i];
    if (c == ' ' || c == '\t' || c == '\r' || c == ',') { ++i; continue; }
    if (c == '-' && i + 1 < line.size() && line[i + 1] == '-') break;
    Token t;
    t.col = static_cast<int>(i) + 1;
    if (c == '"') {
      std::size_t end = line.find('"', i + 1);
      if (end == std::string_view::npos)
        throw InputError{badInput(SourceLocation{path, line_no, t.col}, "unterminated quoted name")};
      t.text = std::string(line.substr(i + 1, end - i - 1));
      t.quoted = true;
      i = end + 1;
    } else {
      std::size_t end = i;
      while (end < line.size() && line[end] != ' ' && line[end] != '\t' && line[end] != '\r' && line[end] != ',') ++end;
      t.text = std::string(line.substr(i, end - i));
      i = end;
    }
    out.push_back(std::move(t));
  }
  return out;
}

class Reader {
 public:
  Reader(std::string_view text, const std::string& path) : text_(text), path_(path) { world_.path = path; }

  World run() {
    std::size_t start = 0;
    int line_no = 0;
    while (start <= text_.size()) {
      std::size_t end = text_.find('\n', start);
      if (end == std::string_view::npos) end = text_.size();
      ++line_no;
      line(tokenize(text_.substr(start, end - start), path_, line_no), line_no);
      if (end == text_.size()) break;
      start = end + 1;
    }
    closePolyline();
    return world_;
  }

 private:
  [[noreturn]] void fail(int line, int col, const std::string& msg) const {
    throw InputError{badInput(SourceLocation{path_, line, col}, msg)};
  }
  double need(const std::vector<Token>& t, std::size_t i, int line, const char* what) const {
    if (i >= t.size()) fail(line, t.empty() ? 1 : t.back().col + static_cast<int>(t.back().text.size()), std::string("expected ") + what);
    auto v = number(t[i]);
    if (!v) fail(line, t[i].col, std::string("expected ") + what + ", got '" + t[i].text + "'");
    return *v;
  }

  void line(const std::vector<Token>& t, int line_no) {
    if (t.empty()) {
      closePolyline();
      return;
    }
    if (poly_ && number(t[0])) {  // a WALL / BOUNDARY point list continues
      coords(t, 0, line_no);
      return;
    }
    closePolyline();
    std::string key = upper(t[0].text);
    if (key == "MISSION-AREA") {
      world_.has_area = true;
      world_.width = need(t, 1, line_no, "the mission area's width");
      world_.height = need(t, 2, line_no, "the mission area's height");
      if (!(world_.width > 0) || !(world_.height > 0)) fail(line_no, t[1].col, "the mission area must have a positive size");
    } else if (key == "ORIGIN") {
      world_.origin.x = need(t, 1, line_no, "the origin's x");
      world_.origin.y = need(t, 2, line_no, "the origin's y");
    } else if (key == "OBSTACLE") {
      Obstacle o;
      o.x = need(t, 1, line_no, "the obstacle's x");
      o.y = need(t, 2, line_no, "the obstacle's y");
      o.r = need(t, 3, line_no, "the obstacle's radius");
      if (o.r < 0) fail(line_no, t[3].col, "negative obstacle radius");
      o.where = SourceLocation{path_, line_no, t[0].col};
      world_.obstacles.push_back(o);
    } else if (key == "WALL" || key == "BOUNDARY") {
      poly_ = Polyline{};
      poly_->where = SourceLocation{path_, line_no, t[0].col};
      poly_is_wall_ = key == "WALL";
      std::size_t i = 1;
      if (i < t.size() && (t[i].quoted || !number(t[i]))) poly_->name = t[i++].text;
      coords(t, i, line_no);
    }
    // Every other item (SCENARIO, SITE, PP, OBJECT, Obj, AA, ROOM, DOOR, ...) is not needed here.
  }

  void coords(const std::vector<Token>& t, std::size_t from, int line_no) {
    for (std::size_t i = from; i < t.size(); ++i) {
      auto v = number(t[i]);
      if (!v) fail(line_no, t[i].col, "expected a coordinate, got '" + t[i].text + "'");
      pending_.push_back(*v);
      if (pending_.size() == 2) {
        poly_->points.push_back(WorldPoint{pending_[0], pending_[1]});
        pending_.clear();
      }
    }
    last_line_ = line_no;
  }

  void closePolyline() {
    if (!poly_) return;
    if (!pending_.empty()) fail(last_line_, 1, "odd number of coordinates in the point list started at " + poly_->where.str());
    (poly_is_wall_ ? world_.walls : world_.boundaries).push_back(std::move(*poly_));
    poly_.reset();
  }

  std::string_view text_;
  std::string path_;
  World world_;
  std::optional<Polyline> poly_;
  bool poly_is_wall_ = false;
  std::vector<double> pending_;
  int last_line_ = 0;
};

}  // namespace

Expected<World> readOvl(std::string_view text, const std::string& path) {
  try {
    return Reader(text, path).run();
  } catch (const InputError& e) {
    return e.error;
  }
}

Expected<World> readOvlFile(const std::string& path) {
  auto text = readFile(path, std::size_t{256} << 20);
  if (!text) return text.error();
  return readOvl(text.value(), path);
}

}  // namespace mforge::verify
