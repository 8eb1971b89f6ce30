#include "perception/registration/pcl_console.h"

#include <pcl/console/print.h>

namespace meshgrasp {

void SetPclConsoleVerbose(bool verbose) {
  // PCL prints ICP's "Not enough correspondences found" as an error (PCL_ERROR in icp.hpp),
  // though it is an outcome the caller handles: quiet keeps to what PCL always prints.
  pcl::console::setVerbosityLevel(verbose ? pcl::console::L_WARN : pcl::console::L_ALWAYS);
}

}  // namespace meshgrasp
