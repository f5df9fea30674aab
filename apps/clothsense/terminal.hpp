#pragma once
// Terminal output of the tool: progress bars on stderr (only when it is a terminal) and messages.

#include <string>

#include "clothsense/core/progress.hpp"

namespace clothsense::app {

/// A progress callback that draws "stage [#####     ] 12/40" on stderr when stderr is a terminal,
/// and prints nothing otherwise (logs and CI stay clean). `quiet` turns it off.
core::ProgressFn progress_bar(bool quiet = false);

/// Ends a progress line started by progress_bar (prints a newline if one is open).
void end_progress();

}  // namespace clothsense::app
