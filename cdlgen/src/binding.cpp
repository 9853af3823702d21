// Binding file reader: see binding.hpp and docs/formats/binding.md.
//
// A small JSON reader of its own (rather than nlohmann's) because every error must name the line and
// column of the offending value, and numbers are kept as written ("91.0" stays "91.0" in the CDL).
#include "mforge/cdlgen/binding.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <set>

#include "mforge/support/files.hpp"

namespace mforge::cdl {
namespace {

constexpr int kMaxDepth = 64;

struct JValue {
  enum class Kind { kNull, kBool, kNumber, kString, kArray, kObject };
  Kind kind = Kind::kNull;
  bool boolean = false;
  std::string text;  // kNumber: as written; kString: decoded
  std::vector<JValue> items;                          // kArray
  std::vector<std::pair<std::string, JValue>> members;  // kObject, in file order
  std::vector<SourceLocation> key_where;                // kObject: where each key starts
  SourceLocation where;
  std::string pointer;

  const JValue* find(const std::string& key) const {
    for (const auto& [k, v] : members)
      if (k == key) return &v;
    return nullptr;
  }
};

const char* kindName(JValue::Kind k) {
  switch (k) {
    case JValue::Kind::kNull: return "null";
    case JValue::Kind::kBool: return "a boolean";
    case JValue::Kind::kNumber: return "a number";
    case JValue::Kind::kString: return "a string";
    case JValue::Kind::kArray: return "an array";
    case JValue::Kind::kObject: return "an object";
  }
  return "?";
}

std::string escapePointer(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

class JsonReader {
 public:
  JsonReader(std::string_view text, std::string file) : text_(text), file_(std::move(file)) {}

  JValue document() {
    skipSpace();
    JValue v = value("", 0);
    skipSpace();
    if (pos_ < text_.size()) fail(here(), "unexpected text after the JSON document");
    return v;
  }

 private:
  [[noreturn]] void fail(const SourceLocation& where, const std::string& message) {
    throw InputError{badInput(where, message)};
  }
  SourceLocation here() const { return {file_, line_, col_}; }
  bool atEnd() const { return pos_ >= text_.size(); }
  char peek() const { return atEnd() ? '\0' : text_[pos_]; }
  void advance() {
    if (text_[pos_] == '\n') {
      ++line_;
      col_ = 1;
    } else {
      ++col_;
    }
    ++pos_;
  }
  void skipSpace() {
    while (!atEnd() && (peek() == ' ' || peek() == '\t' || peek() == '\n' || peek() == '\r')) advance();
  }
  void expect(char c, const char* what) {
    if (peek() != c) fail(here(), std::string("expected ") + what);
    advance();
  }

  JValue value(const std::string& pointer, int depth) {
    if (depth > kMaxDepth) fail(here(), "JSON nested deeper than 64 levels");
    JValue v;
    v.where = here();
    v.pointer = pointer;
    char c = peek();
    if (c == '{') {
      v.kind = JValue::Kind::kObject;
      advance();
      skipSpace();
      if (peek() == '}') {
        advance();
        return v;
      }
      std::set<std::string> seen;
      while (true) {
        skipSpace();
        SourceLocation key_at = here();
        if (peek() != '"') fail(here(), "expected a string key");
        std::string key = string();
        if (!seen.insert(key).second) fail(key_at, "duplicate key \"" + key + "\"");
        skipSpace();
        expect(':', "':' after the key");
        skipSpace();
        JValue member = value(pointer + "/" + escapePointer(key), depth + 1);
        v.members.emplace_back(key, std::move(member));
        v.key_where.push_back(key_at);
        skipSpace();
        if (peek() == ',') {
          advance();
          continue;
        }
        expect('}', "',' or '}' in the object");
        return v;
      }
    }
    if (c == '[') {
      v.kind = JValue::Kind::kArray;
      advance();
      skipSpace();
      if (peek() == ']') {
        advance();
        return v;
      }
      while (true) {
        skipSpace();
        v.items.push_back(value(pointer + "/" + std::to_string(v.items.size()), depth + 1));
        skipSpace();
        if (peek() == ',') {
          advance();
          continue;
        }
        expect(']', "',' or ']' in the array");
        return v;
      }
    }
    if (c == '"') {
      v.kind = JValue::Kind::kString;
      v.text = string();
      return v;
    }
    if (c == '-' || (c >= '0' && c <= '9')) {
      v.kind = JValue::Kind::kNumber;
      v.text = number();
      return v;
    }
    for (const char* word : {"true", "false", "null"}) {
      std::string_view w(word);
      if (text_.substr(pos_, w.size()) == w) {
        for (std::size_t i = 0; i < w.size(); ++i) advance();
        v.kind = w == "null" ? JValue::Kind::kNull : JValue::Kind::kBool;
        v.boolean = w == "true";
        return v;
      }
    }
    if (atEnd()) fail(here(), "unexpected end of file: expected a JSON value");
    fail(here(), "expected a JSON value");
  }

  std::string string() {
    SourceLocation start = here();
    advance();  // opening quote
    std::string out;
    while (true) {
      if (atEnd()) fail(start, "unterminated string");
      char c = peek();
      if (c == '"') {
        advance();
        return out;
      }
      if (static_cast<unsigned char>(c) < 0x20) fail(here(), "control character in a string");
      if (c != '\\') {
        out += c;
        advance();
        continue;
      }
      advance();
      if (atEnd()) fail(start, "unterminated string");
      char e = peek();
      advance();
      switch (e) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          unsigned code = 0;
          for (int i = 0; i < 4; ++i) {
            char h = peek();
            int d = (h >= '0' && h <= '9') ? h - '0'
                    : (h >= 'a' && h <= 'f') ? h - 'a' + 10
                    : (h >= 'A' && h <= 'F') ? h - 'A' + 10 : -1;
            if (d < 0) fail(here(), "bad \\u escape");
            code = code * 16 + static_cast<unsigned>(d);
            advance();
          }
          // Names in binding files are ASCII; anything else is kept as UTF-8 of the BMP code point.
          if (code < 0x80) {
            out += static_cast<char>(code);
          } else if (code < 0x800) {
            out += static_cast<char>(0xC0 | (code >> 6));
            out += static_cast<char>(0x80 | (code & 0x3F));
          } else {
            out += static_cast<char>(0xE0 | (code >> 12));
            out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
            out += static_cast<char>(0x80 | (code & 0x3F));
          }
          break;
        }
        default: fail(here(), std::string("bad escape '\\") + e + "'");
      }
    }
  }

  std::string number() {
    SourceLocation start = here();
    std::size_t begin = pos_;
    if (peek() == '-') advance();
    if (peek() == '0') {
      advance();
    } else if (peek() >= '1' && peek() <= '9') {
      while (peek() >= '0' && peek() <= '9') advance();
    } else {
      fail(start, "bad number");
    }
    if (peek() == '.') {
      advance();
      if (!(peek() >= '0' && peek() <= '9')) fail(start, "bad number: digits expected after '.'");
      while (peek() >= '0' && peek() <= '9') advance();
    }
    if (peek() == 'e' || peek() == 'E') {
      advance();
      if (peek() == '+' || peek() == '-') advance();
      if (!(peek() >= '0' && peek() <= '9')) fail(start, "bad number: digits expected in the exponent");
      while (peek() >= '0' && peek() <= '9') advance();
    }
    return std::string(text_.substr(begin, pos_ - begin));
  }

  std::string_view text_;
  std::string file_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int col_ = 1;
};

bool isName(const std::string& s) {
  if (s.empty()) return false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    char c = s[i];
    bool alpha = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
    bool digit = c >= '0' && c <= '9';
    if (!(alpha || (i > 0 && digit))) return false;
  }
  return true;
}

// Turns binding JSON into the Binding, checking names and shapes.
class BindingBuilder {
 public:
  BindingBuilder(std::string path, const std::vector<std::string>& actions,
                 const std::vector<std::string>& observations)
      : path_(std::move(path)), actions_(actions), observations_(observations) {}

  Binding build(const JValue& root) {
    Binding b;
    b.path = path_;
    requireKind(root, JValue::Kind::kObject, "the binding file");
    allowKeys(root, {"format", "version", "arch", "robot", "drive", "movement", "start", "actions",
                     "observations", "description"});
    const JValue* format = root.find("format");
    if (!format) fail(root, "missing \"format\": \"mforge-binding\"");
    if (format->kind != JValue::Kind::kString || format->text != "mforge-binding")
      fail(*format, "\"format\" must be \"mforge-binding\"");
    const JValue* version = root.find("version");
    if (!version) fail(root, "missing \"version\": 1");
    if (version->kind != JValue::Kind::kNumber || version->text != std::to_string(kBindingVersion))
      fail(*version, "unsupported binding version (this mforge reads version " +
                         std::to_string(kBindingVersion) + ")");
    if (const JValue* d = root.find("description")) requireKind(*d, JValue::Kind::kString, "\"description\"");
    if (const JValue* arch = root.find("arch")) {
      requireKind(*arch, JValue::Kind::kString, "\"arch\"");
      if (arch->text.empty()) fail(*arch, "\"arch\" must not be empty");
      for (char c : arch->text)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.'))
          fail(*arch, "\"arch\" must be an architecture name such as \"AuRA.urban\"");
      b.arch = arch->text;
    }
    if (const JValue* robot = root.find("robot")) {
      requireKind(*robot, JValue::Kind::kObject, "\"robot\"");
      allowKeys(*robot, {"name", "class"});
      if (const JValue* n = robot->find("name")) b.robot_name = name(*n, "the robot name");
      if (const JValue* c = robot->find("class")) {
        b.robot_class = name(*c, "the robot class");
        b.robot_class_where = c->where;
        b.robot_class_pointer = c->pointer;
      }
    }
    if (const JValue* drive = root.find("drive")) {
      requireKind(*drive, JValue::Kind::kObject, "\"drive\"");
      allowKeys(*drive, {"max_vel", "base_vel", "cautious_vel", "cautious_mode"});
      for (const auto& [key, v] : drive->members) {
        if (key == "cautious_mode") {
          requireKind(v, JValue::Kind::kBool, "\"cautious_mode\"");
        } else {
          velocity(v, key);
        }
        b.drive.push_back(parameter(key, v));
      }
      sortParams(b.drive);
    }
    if (const JValue* movement = root.find("movement")) {
      requireKind(*movement, JValue::Kind::kObject, "\"movement\"");
      allowKeys(*movement, {"base_vel"});
      for (const auto& [key, v] : movement->members) {
        velocity(v, key);
        b.movement.push_back(parameter(key, v));
      }
    }
    if (const JValue* start = root.find("start")) {
      requireKind(*start, JValue::Kind::kObject, "\"start\"");
      allowKeys(*start, {"assemblage", "parameters"});
      b.start = agent(*start, "assemblage");
    }

    b.observations.resize(observations_.size());
    if (const JValue* obs = root.find("observations")) observationTable(*obs, b.observations);

    const JValue* actions = root.find("actions");
    if (!actions) fail(root, "missing \"actions\": every action of the model needs a binding");
    requireKind(*actions, JValue::Kind::kObject, "\"actions\"");
    b.actions.resize(actions_.size());
    std::vector<bool> bound(actions_.size(), false);
    for (std::size_t m = 0; m < actions->members.size(); ++m) {
      const auto& [key, v] = actions->members[m];
      int a = indexOf(actions_, key);
      if (a < 0)
        failAt(actions->key_where[m], v.pointer,
               "unknown action \"" + key + "\" (the model's actions: " + join(actions_) + ")");
      bound[static_cast<std::size_t>(a)] = true;
      b.actions[static_cast<std::size_t>(a)] = action(v, key);
    }
    for (std::size_t a = 0; a < actions_.size(); ++a)
      if (!bound[a]) fail(*actions, "action \"" + actions_[a] + "\" of the model has no binding");
    return b;
  }

 private:
  [[noreturn]] void failAt(const SourceLocation& where, const std::string& pointer, const std::string& message) {
    throw InputError{badInput(where, message + (pointer.empty() ? "" : " (at " + pointer + ")"))};
  }
  [[noreturn]] void fail(const JValue& v, const std::string& message) {
    failAt(v.where, v.pointer.empty() ? "/" : v.pointer, message);
  }

  void requireKind(const JValue& v, JValue::Kind kind, const std::string& what) {
    if (v.kind != kind) fail(v, what + " must be " + kindName(kind) + ", not " + kindName(v.kind));
  }

  void allowKeys(const JValue& obj, std::initializer_list<const char*> keys) {
    for (std::size_t m = 0; m < obj.members.size(); ++m) {
      const std::string& k = obj.members[m].first;
      bool ok = false;
      std::string list;
      for (const char* allowed : keys) {
        ok = ok || k == allowed;
        list += std::string(list.empty() ? "" : ", ") + allowed;
      }
      if (!ok) failAt(obj.key_where[m], obj.members[m].second.pointer, "unknown key \"" + k + "\" (expected " + list + ")");
    }
  }

  std::string name(const JValue& v, const std::string& what) {
    requireKind(v, JValue::Kind::kString, what);
    if (!isName(v.text)) fail(v, what + " \"" + v.text + "\" is not a CDL name ([A-Za-z_][A-Za-z0-9_]*)");
    return v.text;
  }

  void velocity(const JValue& v, const std::string& key) {
    requireKind(v, JValue::Kind::kNumber, "\"" + key + "\"");
    if (std::strtod(v.text.c_str(), nullptr) < 0.0) fail(v, "\"" + key + "\" must not be negative");
  }

  static int indexOf(const std::vector<std::string>& names, const std::string& key) {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == key) return static_cast<int>(i);
    return -1;
  }
  static std::string join(const std::vector<std::string>& names) {
    std::string s;
    for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
    return s;
  }
  static void sortParams(std::vector<BoundParameter>& params) {
    std::sort(params.begin(), params.end(),
              [](const BoundParameter& x, const BoundParameter& y) { return x.name < y.name; });
  }

  // A parameter value: number, [x, y] point, [n, ...] list, boolean, object-class names (a string
  // of names or an array of them), or any other initializer text as a string.
  BoundParameter parameter(const std::string& key, const JValue& v) {
    BoundParameter p;
    p.name = key;
    p.where = v.where;
    p.pointer = v.pointer;
    switch (v.kind) {
      case JValue::Kind::kNumber: p.raw = v.text; break;
      case JValue::Kind::kBool: p.raw = v.boolean ? "true" : "false"; break;
      case JValue::Kind::kString: {
        if (v.text.empty()) fail(v, "parameter \"" + key + "\": empty value");
        for (char c : v.text)
          if (c == '{' || c == '}' || c == '\n' || c == '\r' || c == '|')
            fail(v, "parameter \"" + key + "\": the value may not contain braces, '|' or line breaks");
        p.raw = v.text;
        break;
      }
      case JValue::Kind::kArray: {
        if (v.items.empty()) fail(v, "parameter \"" + key + "\": empty array");
        bool numbers = v.items.front().kind == JValue::Kind::kNumber;
        for (const JValue& item : v.items) {
          if (numbers && item.kind != JValue::Kind::kNumber)
            fail(item, "parameter \"" + key + "\": an array of numbers (a point or a list) must hold only numbers");
          if (!numbers) {
            if (item.kind != JValue::Kind::kString || !isName(item.text))
              fail(item, "parameter \"" + key +
                             "\": an array must hold numbers ([x, y]) or object-class names ([\"Mines\", \"Rocks\"])");
          }
          p.raw += (p.raw.empty() ? "" : ", ") + item.text;
        }
        break;
      }
      case JValue::Kind::kNull:
      case JValue::Kind::kObject:
        fail(v, "parameter \"" + key + "\" must be a number, [x, y], a boolean, or a string, not " +
                    kindName(v.kind));
    }
    return p;
  }

  std::vector<BoundParameter> parameters(const JValue& v) {
    requireKind(v, JValue::Kind::kObject, "\"parameters\"");
    std::vector<BoundParameter> out;
    for (std::size_t m = 0; m < v.members.size(); ++m) {
      const auto& [key, value] = v.members[m];
      if (!isName(key)) failAt(v.key_where[m], value.pointer, "parameter name \"" + key + "\" is not a CDL name");
      out.push_back(parameter(key, value));
    }
    sortParams(out);
    return out;
  }

  // {"<kind_key>": NAME, "parameters": {...}, extra...}
  BoundAgent agent(const JValue& v, const char* kind_key) {
    requireKind(v, JValue::Kind::kObject, v.pointer.empty() ? "the entry" : "\"" + v.pointer + "\"");
    BoundAgent a;
    a.where = v.where;
    a.pointer = v.pointer;
    const JValue* n = v.find(kind_key);
    if (!n) fail(v, std::string("missing \"") + kind_key + "\"");
    a.name = name(*n, std::string("the ") + kind_key);
    a.name_where = n->where;
    a.name_pointer = n->pointer;
    if (const JValue* p = v.find("parameters")) a.parameters = parameters(*p);
    return a;
  }

  ObservationBinding observation(const JValue& v) {
    requireKind(v, JValue::Kind::kObject, "an observation binding");
    allowKeys(v, {"trigger", "parameters", "otherwise"});
    ObservationBinding o;
    o.trigger = agent(v, "trigger");
    if (const JValue* ow = v.find("otherwise")) {
      requireKind(*ow, JValue::Kind::kBool, "\"otherwise\"");
      o.otherwise = ow->boolean;
    }
    return o;
  }

  void observationTable(const JValue& v, std::vector<std::optional<ObservationBinding>>& out) {
    requireKind(v, JValue::Kind::kObject, "\"observations\"");
    out.assign(observations_.size(), std::nullopt);
    for (std::size_t m = 0; m < v.members.size(); ++m) {
      const auto& [key, value] = v.members[m];
      int o = indexOf(observations_, key);
      if (o < 0)
        failAt(v.key_where[m], value.pointer,
               "unknown observation \"" + key + "\" (the model's observations: " + join(observations_) + ")");
      out[static_cast<std::size_t>(o)] = observation(value);
    }
  }

  ActionBinding action(const JValue& v, const std::string& action_name) {
    requireKind(v, JValue::Kind::kObject, "the binding of action \"" + action_name + "\"");
    allowKeys(v, {"assemblage", "parameters", "completion", "observe", "ends_mission", "observations"});
    ActionBinding a;
    a.where = v.where;
    a.pointer = v.pointer;
    a.behavior = agent(v, "assemblage");
    if (const JValue* c = v.find("completion")) {
      requireKind(*c, JValue::Kind::kObject, "\"completion\"");
      allowKeys(*c, {"trigger", "parameters"});
      a.completion = agent(*c, "trigger");
    }
    if (const JValue* o = v.find("observe")) {
      requireKind(*o, JValue::Kind::kObject, "\"observe\"");
      allowKeys(*o, {"assemblage", "parameters"});
      a.observe = agent(*o, "assemblage");
    }
    if (const JValue* e = v.find("ends_mission")) {
      if (e->kind == JValue::Kind::kBool) {
        a.ends_mission = e->boolean;
      } else if (e->kind == JValue::Kind::kObject) {
        allowKeys(*e, {"assemblage", "parameters"});
        a.ends_mission = true;
        a.final_state = agent(*e, "assemblage");
        if (!a.completion.present())
          fail(*e, "action \"" + action_name +
                       "\" ends the mission in a final state, so it needs a \"completion\" trigger that says when to enter it");
      } else {
        fail(*e, "\"ends_mission\" must be true, false, or {\"assemblage\": ...}");
      }
    }
    if (!a.ends_mission && !a.completion.present())
      fail(v, "action \"" + action_name +
                  "\" needs a \"completion\" trigger (when it has finished and its observation can be read), "
                  "or \"ends_mission\": true");
    a.observations.resize(observations_.size());
    if (const JValue* obs = v.find("observations")) observationTable(*obs, a.observations);
    return a;
  }

  std::string path_;
  const std::vector<std::string>& actions_;
  const std::vector<std::string>& observations_;
};

}  // namespace

Expected<Binding> readBinding(std::string_view text, const std::string& path,
                              const std::vector<std::string>& actions,
                              const std::vector<std::string>& observations) {
  try {
    JsonReader reader(text, path);
    JValue root = reader.document();
    return BindingBuilder(path, actions, observations).build(root);
  } catch (const InputError& e) {
    return e.error;
  }
}

Expected<Binding> readBindingFile(const std::string& path, const std::vector<std::string>& actions,
                                  const std::vector<std::string>& observations) {
  auto text = readFile(path, std::size_t{16} << 20);
  if (!text) return text.error();
  return readBinding(text.value(), path, actions, observations);
}

const ObservationBinding* observationFor(const Binding& binding, int action, int observation) {
  if (action < 0 || static_cast<std::size_t>(action) >= binding.actions.size()) return nullptr;
  const ActionBinding& a = binding.actions[static_cast<std::size_t>(action)];
  auto o = static_cast<std::size_t>(observation);
  if (o < a.observations.size() && a.observations[o]) return &*a.observations[o];
  if (o < binding.observations.size() && binding.observations[o]) return &*binding.observations[o];
  return nullptr;
}

}  // namespace mforge::cdl
