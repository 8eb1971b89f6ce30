#pragma once
// PCL's console: what PCL prints on its own (warnings such as ICP's "Not enough correspondences
// found. Relax your threshold parameters."). The registrations already report those cases in
// their results (an ICP start that finds no correspondences ends kNeedsNewViewpoint), so the
// messages only repeat them, hundreds of times in a bench.

namespace meshgrasp {

/// Lets PCL's errors and warnings through (`verbose`) or silences them (PCL reports the outcomes
/// this project handles, such as ICP's missing correspondences, as errors; an input problem is
/// this project's InputError before PCL sees it). Process-wide, as PCL's verbosity is: the
/// command-line tool sets it once (quiet unless --verbose); a library user decides for their
/// own process.
void SetPclConsoleVerbose(bool verbose);

}  // namespace meshgrasp
