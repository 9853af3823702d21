#include "cli.hpp"

namespace mforge::cli {
void registerPomdpCommands(CLI::App& app, Dispatcher& dispatcher) {
  auto* pomdp = app.add_subcommand("pomdp", "POMDP models: info, solve, eval, convert, dot");
  pomdp->require_subcommand(1);
  (void)dispatcher;
}
}  // namespace mforge::cli
