#pragma once
// The meshgrasp subcommands. Each Register* adds its subcommand to the app; the tool stays thin:
// it parses flags into options, calls the library and prints the result.

#include <CLI/CLI.hpp>

namespace meshgrasp::tools {

void RegisterObjectsCommand(CLI::App& app);
void RegisterGenerateObjectsCommand(CLI::App& app);

}  // namespace meshgrasp::tools
