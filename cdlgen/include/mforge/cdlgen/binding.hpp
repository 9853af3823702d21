// Binding files: how a POMDP's actions and observations become MissionLab behaviors and triggers
// (docs/formats/binding.md). Each action names the assemblage that performs it (with parameter
// overrides), the completion trigger that says it has finished and its observation can be read, and
// whether it ends the mission; each observation names the trigger that reports it.
//
// readBinding checks the file against the model's action and observation names: unknown names,
// actions without bindings, missing completion triggers, unknown keys and badly shaped values are
// errors that name `file:line:col` and the JSON pointer of the offending value. Whether the
// assemblages, triggers and parameter names exist in a CDL library is checked by generateMission,
// which knows the library in use.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mforge/support/error.hpp"

namespace mforge::cdl {

// One `%name = {value}` override from the binding file.
struct BoundParameter {
  std::string name;       // "Goal_Location"
  std::string raw;        // initializer text without braces: "10, 5"
  SourceLocation where;   // of the value in the binding file
  std::string pointer;    // JSON pointer of the value: "/actions/approach/parameters/Goal_Location"

  friend bool operator==(const BoundParameter& a, const BoundParameter& b) {
    return a.name == b.name && a.raw == b.raw;
  }
};

// A library assemblage or trigger with overrides. `name` is empty when the binding leaves it out.
struct BoundAgent {
  std::string name;                        // "GoTo", "AtGoal"
  std::vector<BoundParameter> parameters;  // sorted by name
  SourceLocation where;                    // of the object that holds it
  std::string pointer;                     // its JSON pointer ("/actions/listen/completion")
  SourceLocation name_where;               // of the name's value
  std::string name_pointer;                // "/actions/listen/completion/trigger"

  bool present() const { return !name.empty(); }
};

// The trigger that reports one observation. An `otherwise` trigger is tested last among the
// observation rules of a state (it is meant to be always true: `Immediate`).
struct ObservationBinding {
  BoundAgent trigger;
  bool otherwise = false;
};

struct ActionBinding {
  BoundAgent behavior;    // the assemblage that performs the action (required)
  BoundAgent completion;  // when the action has finished (required unless `ends_mission: true`)
  BoundAgent observe;     // behavior while the observation is read; absent: `behavior` again
  bool ends_mission = false;
  // ends_mission given as an object: after `completion` the FSA enters a terminal state running this.
  BoundAgent final_state;
  // Per-action overrides of the observation triggers, by model observation index.
  std::vector<std::optional<ObservationBinding>> observations;
  SourceLocation where;
  std::string pointer;
};

struct Binding {
  std::string path;
  int version = 1;
  std::string arch = "AuRA.urban";       // bindArch of the generated mission
  std::string robot_name;                // "" = the generator's default
  std::string robot_class = "MRV2";
  SourceLocation robot_class_where;      // where "robot": {"class"} was given (empty: the default)
  std::string robot_class_pointer;
  BoundAgent start;                      // behavior of the Start state (absent: Stop)
  std::vector<BoundParameter> drive;     // DRIVE settings: max_vel, base_vel, cautious_vel, cautious_mode
  std::vector<BoundParameter> movement;  // the movement binding point's own base_vel
  std::vector<ActionBinding> actions;    // by model action index, one for every action
  std::vector<std::optional<ObservationBinding>> observations;  // by model observation index
};

inline constexpr int kBindingVersion = 1;

// Parses binding JSON `text` (the contents of `path`) for a model with these action and
// observation names.
Expected<Binding> readBinding(std::string_view text, const std::string& path,
                              const std::vector<std::string>& actions,
                              const std::vector<std::string>& observations);

// Reads `path` and calls readBinding.
Expected<Binding> readBindingFile(const std::string& path, const std::vector<std::string>& actions,
                                  const std::vector<std::string>& observations);

// The trigger for `observation` after `action`: the action's own override, else the file-wide one;
// nullptr when neither binds it.
const ObservationBinding* observationFor(const Binding& binding, int action, int observation);

}  // namespace mforge::cdl
