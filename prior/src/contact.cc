#include "phases.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

namespace whirl::prior::internal {

// Runs where the smoothed contact exceeds the threshold, with runs separated by at most
// `merge_gap` frames joined.
std::vector<Run> ContactRuns(const std::vector<double>& smoothed, double threshold, int merge_gap) {
  std::vector<Run> runs;
  const int n = static_cast<int>(smoothed.size());
  for (int i = 0; i < n;) {
    if (!(smoothed[i] > threshold)) {
      ++i;
      continue;
    }
    int j = i;
    while (j + 1 < n && smoothed[j + 1] > threshold) ++j;
    if (!runs.empty() && i - runs.back().end - 1 <= merge_gap) {
      runs.back().end = j;
    } else {
      runs.push_back({i, j});
    }
    i = j + 1;
  }
  return runs;
}

Run ContactSegment(const std::vector<PriorTrackSample>& track, const PriorOptions& options,
                   const std::string& source, HandSide side, int contact_frames) {
  const int n = static_cast<int>(track.size());
  const char* side_name = HandSideName(side);
  std::vector<double> smoothed(n);
  for (int i = 0; i < n; ++i) smoothed[i] = track[i].contact_smoothed;
  std::vector<Run> runs =
      ContactRuns(smoothed, options.contact_threshold, options.merge_gap_frames);
  std::erase_if(runs, [&](const Run& r) { return r.length() < options.min_contact_frames; });
  if (runs.empty()) {
    throw std::invalid_argument(
        source + ": no contact segment: the " + side_name +
        " hand's smoothed contact never exceeds " + std::to_string(options.contact_threshold) +
        " for " + std::to_string(options.min_contact_frames) + " frames (it is in contact in " +
        std::to_string(contact_frames) +
        " scattered frames: detector flicker, not an "
        "interaction)");
  }
  return *std::max_element(runs.begin(), runs.end(), [](const Run& a, const Run& b) {
    return a.length() < b.length();  // max_element keeps the first of equals: the earliest
  });
}

}  // namespace whirl::prior::internal
