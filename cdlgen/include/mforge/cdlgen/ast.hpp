// CDL syntax tree, as the parser builds it (MISSIONLAB.md §2-§4). Every node carries the
// `file:line:col` it starts at. The tree keeps everything cfgedit writes (`<x,y>` positions,
// `|labels|`, initializer text) so the lowering and the writer lose nothing. Plain value types.
#pragma once

#include <string>
#include <vector>

#include "mforge/support/error.hpp"

namespace mforge::cdl {

// cfgedit's `<x,y>`.
struct Gui {
  bool present = false;
  int x = 0;
  int y = 0;
};

struct Link;

// An agent expression (the right-hand side of a link, a group member, a top-level agent).
struct Expr {
  enum class Kind {
    kEmpty,    // `v = ,`: nothing connected
    kAgent,    // [names:] CLASS ( args )
    kGroup,    // [names:] [ args ]
    kRef,      // NAME (a named agent, group or binding point)
    kInit,     // { raw }
    kPushUp,   // {^} or {^Type %name}
    kCaret,    // ^ (bare)
    kRule,     // if [ args ] goto STATE
  };
  Kind kind = Kind::kEmpty;
  SourceLocation where;
  std::vector<std::string> names;  // inline names before ':' (`base:DRIVE`: {"base"})
  std::string name;                // kAgent: class; kRef: referenced name; kRule: target state
  SourceLocation name_where;       // where `name` was written
  std::vector<Link> args;          // kAgent: links; kGroup/kRule: overrides and members
  std::string text;                // kInit: raw text between braces; kPushUp: GUI type ("" if none)
  std::string push_name;           // kPushUp: the %name ("" if none)
  Gui gui;                         // `<x,y>` after the expression
  bool has_label = false;
  std::string label;               // `|label|` after the expression
};

// One element of an argument list: either `LHS = value` (is_link) or a bare member expression.
struct Link {
  bool is_link = true;
  bool pushed = false;        // LHS is %name
  std::string name;           // LHS parameter name (without %)
  bool has_index = false;
  std::string index;          // `members[A]`: "A"
  Gui gui;                    // `<x,y>` after the LHS
  bool has_label = false;
  std::string label;          // `|label|` after the LHS
  SourceLocation where;
  std::vector<Expr> value;    // exactly one element (kEmpty when nothing was written)
};

// A parameter in a def* statement: `[const] TYPE NAME [= {init}]`, `list TYPE NAME`,
// `list [ p, p ]`, or in defRobot `actuator NAME:CLASS` / `sensor NAME:CLASS`.
struct ParamDecl {
  bool is_const = false;
  bool is_list = false;
  std::string role;           // "actuator" / "sensor" (defRobot), else ""
  std::string type;
  std::string name;
  std::string cls;            // defRobot: the sensor/actuator class
  bool has_init = false;
  std::string init;           // raw initializer text
  std::vector<ParamDecl> members;  // `list [ ... ]`
  SourceLocation where;
};

// One top-level statement.
struct Statement {
  enum class Kind {
    kBindArch, kDefType, kDefArch, kDefOp, kDefAgent, kDefIBP, kDefOBP, kDefRBP, kDefSensor,
    kDefActuator, kDefRobot, kDefNamedValue, kInstGroup, kInstBP, kInstAgent, kInstRobot,
    kInstSensor, kInstActuator, kInstOp, kAgent,
  };
  Kind kind = Kind::kAgent;
  SourceLocation where;
  std::string keyword;        // as written ("defType", "deftype", "instBP", ...)
  std::string arch;           // bindArch target, or the `[ARCH]` of a def
  std::string binds;          // `binds NAME`
  std::string type;           // result type of a def
  std::string name;           // defined / instantiated name
  std::string style;          // defOp: FSAstyle|SELECTstyle|MDLstyle|RLstyle; defType: DisplayAs style
  std::string display;        // defType: raw tokens after the DisplayAs style
  Gui gui;                    // inst*: `<x,y>` after the keyword
  bool has_label = false;
  std::string label;          // def*/inst*: `|label|`
  std::vector<ParamDecl> params;
  std::string from;           // inst*: the class after `from` (instBP: binding point class)
  Expr expr;                  // instGroup: the group; instBP/instAgent: the agent; kAgent: the agent
};

struct File {
  std::string path;
  std::vector<Statement> statements;
};

const char* toString(Statement::Kind kind);

}  // namespace mforge::cdl
