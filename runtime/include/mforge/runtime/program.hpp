// The compiled mission: flat tables of FSAs, states, rules, trigger nodes and motor-schema nodes with
// their parameter slots, built once from the Mission IR by compile() (which may allocate). The tables
// are never resized afterwards; the Executor (executor.hpp) steps a private copy without allocating.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mforge/runtime/cbr.hpp"
#include "mforge/runtime/math.hpp"
#include "mforge/runtime/mission.hpp"
#include "mforge/runtime/primitives.hpp"

namespace mforge::runtime {

enum class SchemaKind : std::uint8_t {
  kMoveToGoal,       // MOVE_TO(true, GLOBAL_TO_EGOCENTRIC(goal))                 goal
  kMoveToGoalRadius, // MOVE_TO_GOAL(GLOBAL_TO_EGOCENTRIC(goal), a=success_radius)  goal, a
  kMoveToObject,     // MOVE_TO(IS_VALID_OBJECT(C), OBJECT_LOCATION(C))             classes, range
  kAvoidObstacles,   // AVOID_OBSTACLES(a=sphere, b=margin, DETECT_OBSTACLES(range))
  kSwirlObstacles,   // SWIRL_STATIC_OBSTACLES(a=sphere, b=margin, ...)
  kAvoidObjects,     // AVOID_OBJECTS(a=sphere, b=margin, selected objects)
  kNoise,            // NOISE(persistence)
  kMoveToFreeSpace,  // MOVE_TO_FREE_SPACE(a=horizon, DETECT_OBSTACLES(range))
  kMoveAhead,        // MOVE_AHEAD(a=heading)
  kAvoidPast,        // AVOID_PAST(persistence=h, mark=m) on the robot-global grid
  kBiasVector,       // HeadRelUnitV(goal, a=XComp, b=YComp): unit vector at atan2(b, a) from the goal direction
  kIntercept,        // INTERCEPT(closest of C within range, a=max lead time s): toward where it can be met
};

// GoTo_LM's DATABASE_DOUBLE / DATABASE_INT inputs: the node's weight (and sphere or persistence) come
// from the robot-global learning momentum (learning_momentum.hpp) instead of its CDL values.
enum class LmBinding : std::uint8_t {
  kNone,
  kGoal,       // weight = LM goal gain
  kObstacle,   // weight = LM obstacle gain, a (sphere) = LM sphere of influence
  kWander,     // weight = LM wander gain, persistence = LM wander persistence
};

// GoTo_CBR's DATABASE_DOUBLE / DATABASE_INT inputs: the node's weight (and sphere, persistence or bias
// direction) come from the CBR controller's outputs (cbr.hpp), as posted on the previous cycle.
enum class CbrBinding : std::uint8_t {
  kNone,
  kGoal,       // weight = MoveToGoal_Gain
  kObstacle,   // weight = Obstacle_Gain, a (sphere) = Obstacle_Sphere
  kSphere,     // a (sphere) = Obstacle_Sphere; fixed weight (GoToOutdoor_CBR's extra AVOID_OBSTACLES)
  kNoise,      // weight = Noise_Gain, persistence = Noise_Persistence
  kBias,       // weight = Bias_Vector_Gain, a = Bias_Vector_X, b = Bias_Vector_Y
};

struct SchemaNode {
  SchemaKind kind = SchemaKind::kNoise;
  double weight = 1.0;         // COOP weight
  double a = 0.0, b = 0.0;     // kind-specific parameters (see SchemaKind)
  Vec2 goal;                   // world goal
  double range = 1000.0;       // sensor range
  std::uint32_t classes = 0;
  bool remove_these = false;
  int persistence = 10;
  int mark = 10;
  // state
  bool fresh = true;
  prim::NoiseState noise;
  prim::InterceptState intercept;  // kIntercept: the target's velocity estimate
  // GoTo_LM: which learning-momentum value replaces the CDL's (once the LM routine has run).
  LmBinding lm = LmBinding::kNone;
  // GoTo_CBR: which CBR output replaces the CDL's.
  CbrBinding cbr = CbrBinding::kNone;
};

enum class BehaviorKind : std::uint8_t {
  kCoop,              // sum of weight * schema over [first_schema, first_schema + num_schemas); 0 members = NOOP
  kSubFsa,            // the output of FSA `sub_fsa`
  kHalt,              // HALT
  kTerminateMission,  // TERMINATE_MISSION
  kPickUp,            // PICKUP_OBJECT(closest selected object)
  kDrop,              // DROP_IN_BASKET(closest selected object)
  kQLearn,            // QLEARN coordinator `qlearn` (Program::qlearners)
  kCbr,               // CBRAgent(CBRGetCase(cbr_goal), COOP of the schemas bound to the CBR outputs)
  kResetWorld,        // RESET_WORLD: outputs 0 and ends the episode (the robot counts as completed)
};

struct Behavior {
  BehaviorKind kind = BehaviorKind::kCoop;
  int first_schema = 0;
  int num_schemas = 0;
  int sub_fsa = -1;
  double range = 1.0;          // kPickUp / kDrop
  std::uint32_t classes = 0;
  int qlearn = -1;             // kQLearn: index into Program::qlearners
  Vec2 cbr_goal;               // kCbr: the world goal CBRGetCase measures against
  double cbr_range = 1000.0;   // kCbr: sensor range of the obstacles it reads
};

// A QLEARN reinforcer {state, action, value}; -1000 (kQAny) matches any state / action.
constexpr int kQAny = -1000;
struct QReinforcer {
  int state = kQAny;
  int action = kQAny;
  double value = 0.0;
};

// A QLEARN (RLstyle) coordinator (ALGORITHMS.md §4, docs/runtime.md "QLEARN"): state = current
// assemblage + N_b * (trigger bitmask), actions = the society's assemblages. Its tables are ranges of
// Program::qlearn_triggers, qlearn_actions, reinforcers and q_values, sized by compile().
struct QLearnEntry {
  int first_trigger = 0, num_triggers = 0;       // qlearn_triggers: the root trigger node of each input
  int first_trigger_node = 0, num_trigger_nodes = 0;  // all their trigger nodes (reset on scope)
  int first_action = 0, num_actions = 0;         // qlearn_actions: the behavior of each society member
  int first_reinforcer = 0, num_reinforcers = 0; // reinforcers
  int num_states = 0;                            // num_actions << num_triggers
  int first_q = 0;                               // q_values[first_q + state * num_actions + action]
  double action_timeout = 300.0;                 // cycles before the learner is queried again anyway
  double alpha = 0.1, alpha_decay = 1.0;         // learning rate; per run alpha *= alpha_decay
  double epsilon = 0.1, epsilon_decay = 1.0;     // `random`: exploration probability; per run *= randomDecay
  // state
  bool started = false;
  int action = -1;                               // the running assemblage (action index)
  int prev_state = -1, prev_action = -1;         // the last decision, updated at the next query
  double prev_reward = 0.0;
  std::uint32_t last_bits = 0;
  std::int64_t since_query = 0;                  // cycles since the last query
  std::uint64_t queries = 0, updates = 0;
  double total_reward = 0.0;
};

enum class TriggerKind : std::uint8_t {
  kConstant,        // value
  kAtGoal,          // IS_AT_GOAL(true, GLOBAL_TO_EGOCENTRIC(goal), a=radius)
  kIsAnObject,      // IS_AN_OBJECT(selected objects)
  kNear,            // IS_AT_GOAL(IS_AN_OBJECT(sel), OBJECT_LOCATION(closest sel), a=radius)
  kWait,            // WAIT(a=delay)
  kMovedDistance,   // MOVED_DISTANCE(a=distance)
  kNotProgressing,  // IS_NOT_PROGRESSING(goal, a=patient)
  kDetectSound,     // DETECT_SOUND(a=volume_threshold): the sound level heard is louder than a
  kNot, kAnd, kOr,  // children: left, right (node indices)
};

struct TriggerNode {
  TriggerKind kind = TriggerKind::kConstant;
  bool value = false;
  double a = 0.0;
  Vec2 goal;
  double range = 1000.0;
  std::uint32_t classes = 0;
  bool remove_these = false;
  int left = -1, right = -1;
  // state
  prim::WaitState wait;
  prim::MovedDistanceState moved;
  prim::NotProgressingState progress;
  std::uint64_t evaluations = 0;  // how often it ran (tests and diagnostics)
};

struct RuleEntry {
  int to = -1;                     // state index
  int trigger = -1;                // root trigger node
  int first_node = 0, num_nodes = 0;  // the rule's trigger nodes (reset at state entry)
  std::string trigger_name;        // "AtGoal"
};

struct StateEntry {
  std::string name;                // "Start", "$AN_396"
  std::string label;
  std::string assemblage;          // "GoTo"
  int behavior = -1;
  int first_rule = 0, num_rules = 0;   // the state's rules, file order
  bool terminal() const { return num_rules == 0; }
};

struct FsaEntry {
  std::string name;
  int first_state = 0, num_states = 0;
  int start = 0;                   // state index of Start
  // state
  bool started = false;
  bool entered = false;            // a transition happened last cycle: output repeats last_out
  int current = 0;
  Vec2 last_out;
  std::uint64_t transitions = 0;
};

struct DriveConfig {
  double max_vel = 0.2;
  double base_vel = 0.1;
  double cautious_vel = 0.05;
  bool cautious_mode = false;
  bool spin_variant = false;       // DRIVE_W_SPIN
};

struct Program {
  std::string robot_name;
  std::vector<FsaEntry> fsas;
  std::vector<StateEntry> states;
  std::vector<RuleEntry> rules;
  std::vector<TriggerNode> triggers;
  std::vector<SchemaNode> schemas;
  std::vector<Behavior> behaviors;
  int root_fsa = -1;               // the movement controller is an FSA...
  int root_behavior = -1;          // ...or a single assemblage
  int pantilt_fsa = -1;            // the camera (PANTILT) controller, if the robot has one: an FSA...
  int pantilt_behavior = -1;       // ...or a single assemblage
  bool has_pantilt = false;
  DriveConfig drive;
  bool uses_obstacles = false;     // some node reads DETECT_OBSTACLES
  bool uses_objects = false;       // some node reads DETECT_OBJECTS
  bool uses_sound = false;         // some trigger listens (DETECT_SOUND)
  bool uses_past_grid = false;
  double max_obstacle_range = 0.0; // the farthest DETECT_OBSTACLES range any node asks for
  double max_object_range = 0.0;
  bool uses_lm = false;            // some node reads the learning-momentum values (GoTo_LM)
  std::vector<QLearnEntry> qlearners;
  std::vector<int> qlearn_triggers;        // root trigger nodes, per learner in input order
  std::vector<std::string> qlearn_trigger_names;  // parallel: "Detect"
  std::vector<int> qlearn_actions;         // behaviors, per learner in society order
  std::vector<std::string> qlearn_action_names;   // parallel: "Wander"
  std::vector<QReinforcer> reinforcers;
  std::vector<double> q_values;            // all learners' Q tables; filled by Executor::init (U[1, 2))
  bool uses_cbr = false;           // some state runs GoTo_CBR / GoToOutdoor_CBR
  CbrConfig cbr;                   // the CBR controller's settings
  std::vector<CbrCase> cbr_cases;  // its case library (plain data; casebase reads the files)
  // The library's case names, parallel to cbr_cases (empty: none given), for the library the robot saves.
  std::vector<std::string> cbr_case_names;
};

// Why a mission cannot be loaded: one line that names the offending state / trigger / primitive.
struct LoadError {
  std::string message;
};

// Compiles robot `robot_index` of `mission` (its movement output). Returns false and fills `error`
// for anything the runtime cannot execute exactly: an unknown assemblage or trigger name, a
// primitive the runtime does not implement (named), a parameter of the wrong type, an unknown object
// class. Never throws.
bool compile(const Mission& mission, int robot_index, Program& out, LoadError& error);

// What compile() needs beyond the IR: the CBR case library and settings for GoTo_CBR /
// GoToOutdoor_CBR (a mission with a CBR state and no library is a load error).
struct CompileInputs {
  const std::vector<CbrCase>* cbr_cases = nullptr;
  const std::vector<std::string>* cbr_case_names = nullptr;  // parallel to cbr_cases (optional)
  CbrConfig cbr;
};
bool compile(const Mission& mission, int robot_index, const CompileInputs& inputs, Program& out, LoadError& error);

// Object-class names (MISSIONLAB §9 / PRIMITIVES §2) -> class bits; false for an unknown name.
bool classBitsForName(const std::string& name, std::uint32_t& bits);

}  // namespace mforge::runtime
