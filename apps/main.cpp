// chicane: the command line. Parsing and wiring only; the work lives in the libraries.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"chicane: model-based control research platform for the IAC AV-24"};
  app.require_subcommand(1);
  auto* version = app.add_subcommand("version", "Print the chicane version");
  version->callback([] { std::cout << "chicane " << CHICANE_VERSION << "\n"; });
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "chicane: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
