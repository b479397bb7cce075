// The `squall` subcommands. Each returns the process exit code; errors are thrown as
// squall::Error and reported by main.
#pragma once

#include <string>

namespace squall::cli {

int devices();
int conformance(const std::string& backend, const std::string& platform, const std::string& only, bool validation);

}  // namespace squall::cli
