#pragma once
// Code version and the conventions every lode output records (docs/conventions.md §2).

#include <string_view>

namespace lode {

// Project version plus `git describe` of the source tree at configure time.
std::string_view Version();

// One-paragraph statement of lode's sign and angle conventions, for output headers.
std::string_view Conventions();

}  // namespace lode
