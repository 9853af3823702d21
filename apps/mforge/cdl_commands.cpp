#include "cli.hpp"

namespace mforge::cli {
// Owned by the CDL front end work (issue 3): cdl check|fmt|dot and cdlgen.
void registerCdlCommands(CLI::App& app, Dispatcher& dispatcher) { (void)app; (void)dispatcher; }
}  // namespace mforge::cli
