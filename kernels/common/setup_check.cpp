#include "common/setup_check.hpp"

#include <stdexcept>
#include <string>

namespace shearbench::common {

void check_reach(const LeesEdwardsBox& box, double reach) {
  if (!(reach > 0.0) || !(box.side > 2.0 * reach)) {
    throw std::invalid_argument("box side L = " + std::to_string(box.side) +
                                " is too small for the neighbour reach r0 + skin = " + std::to_string(reach) +
                                ": it must exceed 2 (r0 + skin) so that a pair sees one image");
  }
}

const KernelSetup& checked_setup(const KernelSetup& setup, std::string_view kernel_name, int max_threads) {
  if (setup.threads < 1 || setup.threads > max_threads) {
    throw std::invalid_argument("threads = " + std::to_string(setup.threads) + " is out of range for kernel '" +
                                std::string(kernel_name) + "': it must be between 1 and " +
                                std::to_string(max_threads));
  }
  if (!(setup.skin >= 0.0)) {
    throw std::invalid_argument("skin = " + std::to_string(setup.skin) + " is out of range: it must be >= 0");
  }
  check_reach(setup.box, setup.law.contact_distance + setup.skin);
  return setup;
}

}  // namespace shearbench::common
