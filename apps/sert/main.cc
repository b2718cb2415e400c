// `sert`: the command line of SERT. main sets the malloc tunables, registers the
// subcommands and maps errors to exit codes: bad input (sert::InputError, a command-line
// parse error) prints one line `sert: error: ...` and exits 2; a diverged training (NaN or
// Inf in a loss) exits 3; any other failure exits 1. Every message is one line of printable
// text of bounded length (core/text.h): a control byte or NUL in a value is escaped, not
// printed or cut at. Running out of memory (std::bad_alloc) is reported as bad input (exit 2):
// the sizes that asked for the memory came from the config or a file.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <new>
#include <string>

#include "commands.h"
#include "sert/core/error.h"
#include "sert/core/malloc_tuning.h"
#include "sert/core/text.h"

namespace {

// Messages quote values already cut to 200 bytes each; the whole line is cut at this.
constexpr size_t kMaxMessageBytes = 2000;

int Fail(int code, const std::string& message) {
  const std::string line = "sert: error: " + sert::Printable(message, kMaxMessageBytes) + "\n";
  std::fwrite(line.data(), 1, line.size(), stderr);
  return code;
}

int Main(int argc, char** argv) {
  CLI::App app{"SERT: fault-tolerant multi-agent coverage path planning (UAV-UGV)", "sert"};
  app.set_version_flag("--version", "sert " + std::string(sert::cli::kVersion));
  sert::cli::AddSimulateCommand(app);
  sert::cli::AddTrainCommand(app);
  sert::cli::AddEvalCommand(app);
  sert::cli::AddMapCommand(app);
  sert::cli::AddExperimentCommand(app);
  sert::cli::AddRenderCommand(app);
  sert::cli::AddViewCommand(app);
  try {
    app.parse(argc, argv);
    if (app.get_subcommands().empty()) {
      std::string names;
      for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
        names += (names.empty() ? "" : ", ") + sub->get_name();
      }
      return Fail(2, "give a command: " + names + " (see sert --help)");
    }
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help, --version
  } catch (const CLI::ParseError& e) {
    return Fail(2, std::string(e.what()) + " (see --help)");
  } catch (const sert::InputError& e) {
    return Fail(2, e.what());
  } catch (const sert::NumericError& e) {
    return Fail(3, e.what());
  } catch (const std::bad_alloc&) {
    return Fail(2,
                "out of memory: the config asks for more memory than this machine has (see "
                "README, Robustness: learner.hidden, learner.batch_size, replay.capacity)");
  } catch (const std::exception& e) {
    return Fail(1, e.what());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  sert::SetMallocTunables();
  try {
    return Main(argc, argv);
  } catch (...) {
    std::fputs("sert: error: unexpected failure\n", stderr);
    return 1;
  }
}
