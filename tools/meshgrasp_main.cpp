// meshgrasp: simulation-in-the-loop testbed for model-based robotic grasping.
#include <exception>
#include <iostream>

#include "perception/error.h"
#include "tools/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"meshgrasp: model-based robotic grasping testbed (RGB-D + 3D meshes)"};
  app.require_subcommand(1);
  meshgrasp::tools::RegisterObjectsCommand(app);
  meshgrasp::tools::RegisterGenerateObjectsCommand(app);
  meshgrasp::tools::RegisterRenderCommand(app);
  meshgrasp::tools::RegisterDetectCommand(app);
  meshgrasp::tools::RegisterDatagenCommand(app);
  meshgrasp::tools::RegisterTrainCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return app.exit(error);
  } catch (const meshgrasp::InputError& error) {
    std::cerr << "meshgrasp: error: " << error.what() << "\n";
    return 2;
  } catch (const std::exception& error) {
    std::cerr << "meshgrasp: internal error: " << error.what() << "\n";
    return 3;
  }
  return 0;
}
