#include "cli.hpp"

namespace mforge::cli {
// Owned by the verifier work (issue 3): mforge verify.
void registerVerifyCommands(CLI::App& app, Dispatcher& dispatcher) { (void)app; (void)dispatcher; }
}  // namespace mforge::cli
