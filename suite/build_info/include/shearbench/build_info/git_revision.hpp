#pragma once
// The git revision of the source tree this binary was built from, found at
// build time (suite/build_info/write_git_revision.cmake): 12 hex digits, with
// "-modified" when tracked files outside results/ differed from that commit,
// or "unknown" when the tree was not a git checkout.

namespace shearbench {

[[nodiscard]] const char* git_revision() noexcept;

}  // namespace shearbench
