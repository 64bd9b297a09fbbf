#pragma once
// Reading a cost profile for the schedule simulator (`hemoloop scaling --costs FILE`), e.g.
// bench/paper_table4.json. The format (JSON):
//   {
//     "source": "where the numbers come from",            optional text
//     "note": "...",                                       optional text
//     "tasks": [                                            one entry per task kind, in submission order
//       {"kind": "F", "count": 107, "cost_s": 3.847, "note": "..."},   kind F, C, H or R, each at most once;
//       ...                                                 count a whole number 0 … 1000000;
//     ],                                                    cost_s: seconds per unsplit task, finite, ≥ 0
//     "split_repeated_fraction": 0,                         optional, in [0, 1] (default 0)
//     "overhead_s": 0                                       optional, finite, ≥ 0 (default 0)
//   }
// (parallel/CostProfile.hpp says what the last two mean.) Every problem is reported at once, each
// naming the file, the JSON path, the value and what is accepted; unknown keys are problems too.

#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "parallel/CostProfile.hpp"

namespace hemoloop::io {

struct CostProfileFile {
  parallel::CostProfile profile;
  std::string source;  ///< the file's "source" text, empty if none
};

/// The file could not be read, is not JSON, or its content is refused. what() is
/// "FILE: N problem(s) in the cost profile" followed by one line "  FILE: /json/path: message" each.
class CostFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads and checks `path`. Throws CostFileError.
CostProfileFile readCostProfile(const std::string& path);
/// Checks a parsed document; `file` names it in messages. Throws CostFileError.
CostProfileFile parseCostProfile(const nlohmann::json& doc, const std::string& file);

}  // namespace hemoloop::io
