// featurelines command-line tool: a thin layer over the library. This file holds the only
// catch in the program: every error becomes one line on stderr and a distinct exit code.
#include <climits>
#include <csignal>
#include <cstdio>
#include <iostream>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include "commands.h"
#include "featurelines/cancel.h"
#include "featurelines/errors.h"

namespace {
extern "C" void on_interrupt(int) { fl::request_cancel(); }
}  // namespace

int main(int argc, char** argv) {
#ifdef __GLIBC__
  // A run allocates and frees arrays of tens to hundreds of MiB stage after stage. By default
  // glibc maps each one afresh and unmaps it on free, so every stage pays the first-touch page
  // faults again (about 3 ms per MiB on the machines we measure on). From the heap, never
  // trimmed, later stages reuse pages already faulted in; the peak is about the same.
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, INT_MAX);
#endif
  // The first Ctrl-C asks the run to stop at the next stage boundary (outputs are atomic, so
  // nothing half-written is left); SA_RESETHAND makes a second one terminate at once.
  struct sigaction action {};
  action.sa_handler = on_interrupt;
  action.sa_flags = SA_RESETHAND;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);

  CLI::App app{
      "featurelines: surface-feature lines (sharp edges, fillet boundaries, direction turns,\n"
      "convex/concave boundaries) on triangle meshes, by the normal tensor framework."};
  app.set_version_flag("--version", std::string("featurelines ") + FL_VERSION);
  app.require_subcommand(1);
  fl::app::add_extract_command(app);
  fl::app::add_batch_command(app);
#ifdef FL_HAVE_GENERATE
  fl::app::add_generate_command(app);
  fl::app::add_evaluate_command(app);
#endif
#ifdef FL_HAVE_BENCH_COMMAND
  fl::app::add_bench_command(app);
#endif
#ifdef FL_HAVE_ABC
  fl::app::add_abc_truth_command(app);
#endif
#ifdef FL_HAVE_RENDER
  fl::app::add_render_command(app);
#endif
#ifdef FL_HAVE_VIEWER
  fl::app::add_view_command(app);
#endif

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "featurelines: error: " << e.what() << " (see --help)\n";
    return fl::app::kExitUsage;
  } catch (const fl::app::CommandExit& e) {
    return e.code;
  } catch (const fl::Cancelled&) {
    std::cerr << "featurelines: interrupted; no output written\n";
    return fl::app::kExitInterrupted;
  } catch (const fl::InvalidInput& e) {
    std::cerr << "featurelines: error: " << e.what() << '\n';
    return fl::app::kExitBadInput;
  } catch (const fl::IoError& e) {
    std::cerr << "featurelines: error: " << e.what() << '\n';
    return fl::app::kExitBadInput;
  } catch (const std::bad_alloc&) {
    std::cerr << "featurelines: error: out of memory\n";
    return fl::app::kExitInternal;
  } catch (const std::exception& e) {
    std::cerr << "featurelines: internal error: " << e.what() << '\n';
    return fl::app::kExitInternal;
  }
  return fl::app::kExitOk;
}
