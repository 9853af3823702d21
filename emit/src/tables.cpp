// The table writer of `mforge runtime emit`: a compiled Program as constant C++ tables
// (mission_tables.cpp) plus the function that rebuilds the Program from them at start-up.
//
// Each Program struct gets one row struct in the generated file, whose members mirror the struct's
// configuration fields. The fields are listed ONCE per struct, in the fields() overloads below; the
// row declaration, the row values and the copy from row to struct are all generated from that list.
// To carry a new field to the robot, add one line `v("name", x.name);` to its struct's list (a field
// of a nested struct is `v("drive.max_vel", p.drive.max_vel)`); a new table of Program is one line in
// forEachTable(). Supported field types: bool, integers, enums, double, Vec2, std::string,
// std::vector of an arithmetic type or of std::string, and fixed arrays of those scalars (arrayField: one field per
// element); a nested struct is listed through its dotted paths (see fields(CbrConfig)). Execution state (the fields program.hpp marks "state") is not
// listed: it starts at its defaults and Executor::init resets it.
#include <cctype>
#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include <fmt/format.h>

#include "mforge/emit/emit.hpp"

namespace mforge::emit {

namespace rt = mforge::runtime;

namespace {

// ---- the fields of each struct (the one place to add a field) -------------------------------

// A fixed-size array member: one field per element, "name[i]".
template <class V, class T, std::size_t N>
void arrayField(V& v, const std::string& name, const T (&a)[N]) {
  for (std::size_t i = 0; i < N; ++i) v(fmt::format("{}[{}]", name, i).c_str(), a[i]);
}

template <class V>
void fields(V& v, const rt::CbrConfig& c, const std::string& p) {
  auto f = [&](const char* name, const auto& x) { v((p + name).c_str(), x); };
  f("features.num_regions", c.features.num_regions);
  f("features.inflate", c.features.inflate);
  f("features.dense_enough", c.features.dense_enough);
  f("features.max_speed", c.features.max_speed);
  f("features.short_long_window", c.features.short_long_window);
  f("features.short_short_window", c.features.short_short_window);
  f("features.long_long_window", c.features.long_long_window);
  f("features.long_short_window", c.features.long_short_window);
  f("features.short_start_offset", c.features.short_start_offset);
  f("features.long_start_offset", c.features.long_start_offset);
  f("sqrt_similarity", c.sqrt_similarity);
  f("d_min", c.d_min);
  f("d_max", c.d_max);
  f("sigma_spatial", c.sigma_spatial);
  f("sigma_temporal", c.sigma_temporal);
  f("sigma_bestness", c.sigma_bestness);
  f("w_success", c.w_success);
  f("w_temporal", c.w_temporal);
  f("w_spatial", c.w_spatial);
  f("time_units", c.time_units);
  f("max_apply_time", c.max_apply_time);
  f("sim_low", c.sim_low);
  f("sim_high", c.sim_high);
  f("sim_diff", c.sim_diff);
  f("long_thresh", c.long_thresh);
  f("short_thresh", c.short_thresh);
  f("short_low_thresh", c.short_low_thresh);
  f("adapt_delta", c.adapt_delta);
  f("adapt_random", c.adapt_random);
  f("smooth_f", c.smooth_f);
  f("learn", c.learn);
  f("library_cap", c.library_cap);
  f("round_outputs", c.round_outputs);
}

template <class V>
void fields(V& v, const rt::CbrCase& c) {
  v("id", c.id);
  v("features.spatial.goal_distance", c.features.spatial.goal_distance);
  v("features.spatial.num_regions", c.features.spatial.num_regions);
  arrayField(v, "features.spatial.density", c.features.spatial.density);
  arrayField(v, "features.spatial.distance", c.features.spatial.distance);
  v("features.short_term", c.features.short_term);
  v("features.long_term", c.features.long_term);
  v("features.case_time", c.features.case_time);
  arrayField(v, "out", c.out);
  arrayField(v, "adapt", c.adapt);
  v("has_adaptation", c.has_adaptation);
  arrayField(v, "adaptation", c.adaptation);
  v("success", c.success);
  v("heur_thresh", c.heur_thresh);
  v("improvement", c.improvement);
  v("uses", c.uses);
  v("activation", c.activation);
}

template <class V>
void fields(V& v, const rt::Program& p) {
  v("robot_name", p.robot_name);
  v("root_fsa", p.root_fsa);
  v("root_behavior", p.root_behavior);
  v("pantilt_fsa", p.pantilt_fsa);
  v("pantilt_behavior", p.pantilt_behavior);
  v("has_pantilt", p.has_pantilt);
  v("drive.max_vel", p.drive.max_vel);
  v("drive.base_vel", p.drive.base_vel);
  v("drive.cautious_vel", p.drive.cautious_vel);
  v("drive.cautious_mode", p.drive.cautious_mode);
  v("drive.spin_variant", p.drive.spin_variant);
  v("uses_obstacles", p.uses_obstacles);
  v("uses_objects", p.uses_objects);
  v("uses_sound", p.uses_sound);
  v("uses_past_grid", p.uses_past_grid);
  v("max_obstacle_range", p.max_obstacle_range);
  v("max_object_range", p.max_object_range);
  v("uses_lm", p.uses_lm);
  v("qlearn_triggers", p.qlearn_triggers);
  v("qlearn_trigger_names", p.qlearn_trigger_names);  // for the Q-table files the robot saves
  v("qlearn_actions", p.qlearn_actions);
  v("qlearn_action_names", p.qlearn_action_names);
  v("q_values", p.q_values);  // sized by compile(); Executor::init draws the initial values
  v("uses_cbr", p.uses_cbr);
  v("cbr_case_names", p.cbr_case_names);  // for the case library the robot saves
  fields(v, p.cbr, "cbr.");
}

template <class V>
void fields(V& v, const rt::QLearnEntry& q) {
  v("first_trigger", q.first_trigger);
  v("num_triggers", q.num_triggers);
  v("first_trigger_node", q.first_trigger_node);
  v("num_trigger_nodes", q.num_trigger_nodes);
  v("first_action", q.first_action);
  v("num_actions", q.num_actions);
  v("first_reinforcer", q.first_reinforcer);
  v("num_reinforcers", q.num_reinforcers);
  v("num_states", q.num_states);
  v("first_q", q.first_q);
  v("action_timeout", q.action_timeout);
  v("alpha", q.alpha);
  v("alpha_decay", q.alpha_decay);
  v("epsilon", q.epsilon);
  v("epsilon_decay", q.epsilon_decay);
}

template <class V>
void fields(V& v, const rt::QReinforcer& r) {
  v("state", r.state);
  v("action", r.action);
  v("value", r.value);
}

template <class V>
void fields(V& v, const rt::FsaEntry& f) {
  v("name", f.name);
  v("first_state", f.first_state);
  v("num_states", f.num_states);
  v("start", f.start);
}

template <class V>
void fields(V& v, const rt::StateEntry& s) {
  v("name", s.name);
  v("label", s.label);
  v("assemblage", s.assemblage);
  v("behavior", s.behavior);
  v("first_rule", s.first_rule);
  v("num_rules", s.num_rules);
}

template <class V>
void fields(V& v, const rt::RuleEntry& r) {
  v("to", r.to);
  v("trigger", r.trigger);
  v("first_node", r.first_node);
  v("num_nodes", r.num_nodes);
  v("trigger_name", r.trigger_name);
}

template <class V>
void fields(V& v, const rt::TriggerNode& t) {
  v("kind", t.kind);
  v("value", t.value);
  v("a", t.a);
  v("goal", t.goal);
  v("range", t.range);
  v("classes", t.classes);
  v("remove_these", t.remove_these);
  v("left", t.left);
  v("right", t.right);
}

template <class V>
void fields(V& v, const rt::SchemaNode& s) {
  v("kind", s.kind);
  v("weight", s.weight);
  v("a", s.a);
  v("b", s.b);
  v("goal", s.goal);
  v("range", s.range);
  v("classes", s.classes);
  v("remove_these", s.remove_these);
  v("persistence", s.persistence);
  v("mark", s.mark);
  v("lm", s.lm);
  v("cbr", s.cbr);
}

template <class V>
void fields(V& v, const rt::Behavior& b) {
  v("kind", b.kind);
  v("first_schema", b.first_schema);
  v("num_schemas", b.num_schemas);
  v("sub_fsa", b.sub_fsa);
  v("range", b.range);
  v("classes", b.classes);
  v("qlearn", b.qlearn);
  v("cbr_goal", b.cbr_goal);
  v("cbr_range", b.cbr_range);
}

// The tables of Program: (member, element type name, rows).
template <class F>
void forEachTable(const rt::Program& p, F&& table) {
  table("fsas", "FsaEntry", p.fsas);
  table("states", "StateEntry", p.states);
  table("rules", "RuleEntry", p.rules);
  table("triggers", "TriggerNode", p.triggers);
  table("schemas", "SchemaNode", p.schemas);
  table("behaviors", "Behavior", p.behaviors);
  table("qlearners", "QLearnEntry", p.qlearners);
  table("reinforcers", "QReinforcer", p.reinforcers);
  table("cbr_cases", "CbrCase", p.cbr_cases);
}

// ---- literals --------------------------------------------------------------------------------

// An exact C++ double literal: %.17g reads back to the same double (GCC rounds decimal literals
// correctly), with a ".0" where the text would otherwise be an integer.
std::string doubleLiteral(double v) {
  if (std::isnan(v)) return "std::numeric_limits<double>::quiet_NaN()";
  if (std::isinf(v)) return v > 0 ? "std::numeric_limits<double>::infinity()" : "-std::numeric_limits<double>::infinity()";
  std::string s = fmt::format("{:.17g}", v);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::string stringLiteral(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') { out += '\\'; out += static_cast<char>(c); }
    else if (c < 0x20 || c >= 0x7f) out += fmt::format("\\{:03o}", c);  // octal: never swallows a following digit
    else out += static_cast<char>(c);
  }
  return out + "\"";
}

template <class T>
constexpr const char* arithmeticName() {
  if constexpr (std::is_same_v<T, bool>) return "bool";
  else if constexpr (std::is_same_v<T, double>) return "double";
  else if constexpr (std::is_same_v<T, float>) return "float";
  else if constexpr (std::is_same_v<T, int>) return "int";
  else if constexpr (std::is_same_v<T, std::uint32_t>) return "std::uint32_t";
  else if constexpr (std::is_same_v<T, std::int64_t>) return "std::int64_t";
  else if constexpr (std::is_same_v<T, std::uint64_t>) return "std::uint64_t";
  else static_assert(sizeof(T) == 0, "add the element type to arithmeticName()");
}

template <class T>
std::string scalarLiteral(T v) {
  if constexpr (std::is_same_v<T, bool>) return v ? "true" : "false";
  else if constexpr (std::is_enum_v<T>) return fmt::format("{}", static_cast<long long>(v));
  else if constexpr (std::is_floating_point_v<T>) return doubleLiteral(static_cast<double>(v));
  else if constexpr (std::is_signed_v<T>) return fmt::format("{}LL", static_cast<long long>(v));
  else return fmt::format("{}ULL", static_cast<unsigned long long>(v));
}

template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};

// A vector field's side array: its element type in C++ and each element's literal.
template <class T>
std::string elementType() {
  if constexpr (std::is_same_v<T, std::string>) return "char* const";  // an array of string literals
  else return arithmeticName<T>();
}
template <class T>
std::string elementLiteral(const T& v) {
  if constexpr (std::is_same_v<T, std::string>) return stringLiteral(v);
  else return scalarLiteral(v);
}

// ---- the three passes over a field list ------------------------------------------------------

// "cbr.features.inflate" -> cbr_features_inflate, "out[3]" -> out_3.
std::string memberName(const char* path) {
  std::string s;
  for (const char* c = path; *c; ++c) {
    if (*c == '.' || *c == '[') s += '_';
    else if (*c != ']') s += *c;
  }
  return s;
}

// Declares the row struct's members.
struct DeclPass {
  std::string out;
  template <class T>
  void operator()(const char* path, const T&) {
    std::string m = memberName(path);
    if constexpr (std::is_same_v<T, bool>) out += fmt::format("  bool {};\n", m);
    else if constexpr (std::is_floating_point_v<T>) out += fmt::format("  double {};\n", m);
    else if constexpr (std::is_enum_v<T> || std::is_signed_v<T>) out += fmt::format("  long long {};\n", m);
    else if constexpr (std::is_integral_v<T>) out += fmt::format("  unsigned long long {};\n", m);
    else if constexpr (std::is_same_v<T, rt::Vec2>) out += fmt::format("  Vec2 {};\n", m);
    else if constexpr (std::is_same_v<T, std::string>) out += fmt::format("  const char* {};\n", m);
    else if constexpr (IsVector<T>::value)
      out += fmt::format("  const {}* {};\n  std::size_t {}_size;\n", elementType<typename T::value_type>(), m, m);
    else static_assert(sizeof(T) == 0, "add the field type to the table writer's passes");
  }
};

// Writes one row's values; vectors go to side arrays in `arrays`, named after the row.
struct ValuePass {
  std::string& arrays;
  std::string prefix;  // "kSchemas3": unique per row
  std::vector<std::string> values;
  template <class T>
  void operator()(const char* path, const T& v) {
    if constexpr (std::is_same_v<T, rt::Vec2>) values.push_back(fmt::format("Vec2({}, {})", doubleLiteral(v.x), doubleLiteral(v.y)));
    else if constexpr (std::is_same_v<T, std::string>) values.push_back(stringLiteral(v));
    else if constexpr (IsVector<T>::value) {
      if (v.empty()) {
        values.push_back("nullptr");
      } else {
        std::string name = prefix + "_" + memberName(path);
        std::string items;
        for (std::size_t i = 0; i < v.size(); ++i) items += (i ? ", " : "") + elementLiteral(v[i]);
        arrays += fmt::format("constexpr const {} {}[] = {{{}}};\n", elementType<typename T::value_type>(), name, items);
        values.push_back(name);
      }
      values.push_back(fmt::format("{}", v.size()));
    } else {
      values.push_back(scalarLiteral(v));
    }
  }
};

// Copies a row (`r`) into the struct (`o`).
struct CopyPass {
  std::string out;
  std::string indent = "    ";  // inside buildProgram's per-row block
  template <class T>
  void operator()(const char* path, const T&) {
    std::string m = memberName(path);
    if constexpr (std::is_same_v<T, rt::Vec2> || std::is_same_v<T, std::string>)
      out += fmt::format("{}o.{} = r.{};\n", indent, path, m);
    else if constexpr (IsVector<T>::value)
      out += fmt::format("{}if (r.{}_size) o.{}.assign(r.{}, r.{} + r.{}_size);\n", indent, m, path, m, m, m);
    else
      out += fmt::format("{}o.{} = static_cast<std::remove_reference_t<decltype(o.{})>>(r.{});\n", indent, path, path, m);
  }
};

std::string joinValues(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}

}  // namespace

std::string writeTables(const rt::Program& program, const EmitInfo& info) {
  std::string rows;     // row structs and constant tables
  std::string build;    // body of buildProgram()

  // The Program's own fields: one row.
  {
    DeclPass decl;
    fields(decl, rt::Program());
    std::string arrays;
    ValuePass values{arrays, "kProgram", {}};
    fields(values, program);
    CopyPass copy;
    fields(copy, rt::Program());
    rows += fmt::format("struct ProgramRow {{\n{}}};\n{}constexpr ProgramRow kProgram = {{{}}};\n\n", decl.out, arrays,
                        joinValues(values.values));
    build += fmt::format("  {{\n    const ProgramRow& r = kProgram;\n    Program& o = program;\n{}  }}\n", copy.out);
  }

  forEachTable(program, [&](const char* member, const char* type, const auto& table) {
    using Elem = typename std::decay_t<decltype(table)>::value_type;
    std::string row_type = fmt::format("{}Row", type);
    std::string array = fmt::format("k{}", memberName(member));
    array[1] = static_cast<char>(std::toupper(static_cast<unsigned char>(array[1])));
    DeclPass decl;
    fields(decl, Elem());
    rows += fmt::format("struct {} {{\n{}}};\n", row_type, decl.out);
    build += fmt::format("  program.{}.clear();\n", member);
    if (table.empty()) {
      rows += fmt::format("// {}: no rows\n\n", member);
      return;
    }
    std::string arrays, lines;
    for (std::size_t i = 0; i < table.size(); ++i) {
      ValuePass values{arrays, fmt::format("{}{}", array, i), {}};
      fields(values, table[i]);
      lines += fmt::format("    {{{}}},  // {}\n", joinValues(values.values), i);
    }
    CopyPass copy;
    fields(copy, Elem());
    rows += fmt::format("{}constexpr {} {}[] = {{\n{}}};\n\n", arrays, row_type, array, lines);
    build += fmt::format("  program.{}.reserve({});\n  for (const {}& r : {}) {{\n    {} o;\n{}    program.{}.push_back(o);\n  }}\n",
                         member, table.size(), row_type, array, type, copy.out, member);
  });

  std::string out;
  out += fmt::format("// Generated by `mforge runtime emit` from {} (robot {}). Do not edit: re-emit instead.\n",
                     info.mission_path, info.robot_name);
  out += "// The robot's compiled Program as constant tables, and buildProgram(), which rebuilds it at start-up\n";
  out += "// (the only allocation; no parsing). The table writer is emit/src/tables.cpp in mforge.\n";
  out += "#include \"mission_tables.hpp\"\n\n#include <cstddef>\n#include <limits>\n#include <type_traits>\n\n";
  out += "namespace mforge::emitted {\n\nusing namespace mforge::runtime;\n\nnamespace {\n\n";
  out += rows;
  out += "}  // namespace\n\n";
  out += fmt::format("const char* const kMissionFile = {};\nconst char* const kRobotName = {};\n\n",
                     stringLiteral(info.mission_path), stringLiteral(info.robot_name));
  out += "void buildProgram(Program& program) {\n  program = Program();\n";
  out += build;
  out += "}\n\n";
  // Trained Q-tables: constant arrays, loaded after init as `mforge run --qtable` loads them.
  std::string load, runs;
  for (std::size_t k = 0; k < info.qtables.size(); ++k) {
    const TrainedQTable& t = info.qtables[k];
    std::string items;
    for (std::size_t i = 0; i < t.q.size(); ++i) items += (i ? ", " : "") + doubleLiteral(t.q[i]);
    out += fmt::format("constexpr double kTrainedQ{}[] = {{{}}};\n", k, items.empty() ? "0.0" : items);
    load += fmt::format("  ok = executor.setQTable({}, kTrainedQ{}, {}, {}, {}) && ok;\n", t.learner, k, t.q.size(),
                        doubleLiteral(t.alpha), doubleLiteral(t.epsilon));
    runs += fmt::format("  if (learner == {}) return {}LL;\n", t.learner, t.runs);
  }
  out += fmt::format("\nbool afterInit(Executor& executor) {{\n  bool ok = true;\n{}{}  return ok;\n}}\n",
                     load, load.empty() ? "  (void)executor;\n" : "");
  out += fmt::format("\nstd::int64_t trainedRuns(int learner) {{\n{}{}  return 0;\n}}\n", runs,
                     runs.empty() ? "  (void)learner;\n" : "");
  out += "\n}  // namespace mforge::emitted\n";
  return out;
}

}  // namespace mforge::emit
