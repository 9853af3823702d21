#include "cli.hpp"

namespace mforge::cli {
// Owned by the policy-graph → mission work (issue 3): mforge cdlgen.
void registerCdlgenCommands(CLI::App& app, Dispatcher& dispatcher) { (void)app; (void)dispatcher; }
}  // namespace mforge::cli
