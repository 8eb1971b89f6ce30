// meshgrasp: simulation-in-the-loop testbed for model-based robotic grasping.
#include <malloc.h>

#include <exception>
#include <iostream>

#include "perception/core/error.h"
#include "perception/registration/pcl_console.h"
#include "tools/commands.h"

int main(int argc, char** argv) {
  // llvmpipe allocates and frees ~4.5 MB per frame; with glibc's default thresholds that memory
  // goes back to the kernel after every frame and faulting it in again costs more than rendering
  // (DEVELOPERS.md). Keeping it in the heap is a process-wide choice, so the tool makes it, not
  // the library.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 64 << 20);
  CLI::App app{"meshgrasp: model-based robotic grasping testbed (RGB-D + 3D meshes)"};
  app.require_subcommand(1);
  // Third-party warnings (PCL's ICP: "Not enough correspondences found") repeat what the results
  // report; --verbose, before or after the command, lets them through. Option callbacks run
  // before the command's.
  meshgrasp::SetPclConsoleVerbose(false);
  app.fallthrough();  // the commands, registered below, pass --verbose up to here
  app.add_flag_callback(
      "--verbose", [] { meshgrasp::SetPclConsoleVerbose(true); },
      "Let third-party libraries' warnings through (PCL's)");
  meshgrasp::tools::RegisterObjectsCommand(app);
  meshgrasp::tools::RegisterGenerateObjectsCommand(app);
  meshgrasp::tools::RegisterAnnotateCommand(app);
  meshgrasp::tools::RegisterRenderCommand(app);
  meshgrasp::tools::RegisterDetectCommand(app);
  meshgrasp::tools::RegisterDatagenCommand(app);
  meshgrasp::tools::RegisterTrainCommand(app);
  meshgrasp::tools::RegisterBenchCommand(app);
  meshgrasp::tools::RegisterTrialCommand(app);
  meshgrasp::tools::RegisterMergeCommand(app);
  meshgrasp::tools::RegisterReportCommand(app);
  meshgrasp::tools::RegisterEvaluateCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return app.exit(error);
  } catch (const meshgrasp::tools::Failed& failed) {
    std::cerr << "meshgrasp: " << failed.message << "\n";
    return failed.code;
  } catch (const meshgrasp::tools::Interrupted& stop) {
    std::cerr << "meshgrasp: " << stop.message << "\n";
    return 128 + stop.signal;
  } catch (const meshgrasp::InputError& error) {
    std::cerr << "meshgrasp: error: " << error.what() << "\n";
    return 2;
  } catch (const std::exception& error) {
    std::cerr << "meshgrasp: internal error: " << error.what() << "\n";
    return 3;
  }
  return 0;
}
