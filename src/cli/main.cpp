// qbal: how much charge per unit mass does a Lorentz spacecraft need to cancel the SRP drift of
// its node and perigee? Subcommands live in *_command.cpp; this file owns the exit-status contract.
#include <CLI/CLI.hpp>
#include <exception>
#include <memory>
#include <fmt/format.h>
#include <string>
#include <string_view>

#include "commands.hpp"
#include "help_format.hpp"
#include "interrupt_cleanup.hpp"
#include "mpi_world.hpp"
#include "output.hpp"
#include "qbal/errors.hpp"

int main(int argc, char** argv) {
  qbal::cli::install_interrupt_cleanup();
  CLI::App app{
      "qbal " QBAL_VERSION " - charge per unit mass (C/kg) that lets the Lorentz force\n"
      "cancel the drift that solar radiation pressure causes in the node h (the right\n"
      "ascension of the ascending node, RAAN) and the argument of perigee g. SI inside;\n"
      "km, degrees and C/kg at the command line. Exit status: 0 result produced, 2 bad\n"
      "input, 3 solver or internal failure.",
      "qbal"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("qbal ") + QBAL_VERSION);
  qbal::cli::register_commands(app);
  // The verbs' help is 100 columns wide, for their option tables; the top level's fits 80.
  const auto verb_help = std::make_shared<qbal::cli::QbalHelpFormatter>(qbal::cli::verb_help_width);
  for (CLI::App* verb : app.get_subcommands({})) verb->formatter(verb_help);
  app.formatter(std::make_shared<qbal::cli::QbalHelpFormatter>(qbal::cli::top_help_width));
  // After the verbs are registered: each would take it, and end its own help pointing to itself.
  app.footer("Each verb's --help gives its options, outputs and an example: qbal map --help");
  // Bad input is the same on every rank of an MPI job: rank 0 alone says so, not each rank again.
  FILE* const bad_input_to = qbal::cli::MpiWorld::launched_rank() == 0 ? stderr : nullptr;
  const auto refuse = [&](std::string_view message) {
    if (bad_input_to != nullptr) fmt::print(bad_input_to, "qbal: error: {}\n", message);
    return qbal::cli::exit_bad_input;
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ConversionError& e) {
    // CLI11 names the option and the text it could not convert, but not what it wanted.
    std::string_view what = e.what();
    constexpr std::string_view prefix = "Could not convert: ";
    if (what.starts_with(prefix)) what.remove_prefix(prefix.size());
    return refuse(fmt::format("{} is not allowed: a number (an integer where --help says INT; a flag takes no value)",
                              qbal::shown_as_typed(what)));
  } catch (const CLI::ParseError& e) {
    // Point to the help of the subcommand the user was typing, which lists its options.
    const auto chosen = app.get_subcommands();
    // CLI11's message quotes the arguments it could not place: shown as every other error shows input.
    return refuse(fmt::format("{} (see qbal {}--help)", qbal::shown_as_typed(e.what()),
                              chosen.empty() ? std::string() : chosen.front()->get_name() + " "));
  } catch (const qbal::InputError& e) {
    return refuse(e.what());
  } catch (const std::exception& e) {
    fmt::print(stderr, "qbal: failure: {}\n", e.what());
    return qbal::cli::exit_failure;
  }
  return qbal::cli::exit_ok;
}
