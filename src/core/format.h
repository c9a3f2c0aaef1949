#pragma once
/// @file
/// Numbers as text: the shortest decimal form that reads back to the same double, as the config's
/// YAML and its messages write them (the JSON files get the same from nlohmann::json, the CSV
/// tables from std::to_chars).

#include <string>

namespace vantage {

/// The shortest decimal text that `std::strtod` / `std::from_chars` reads back bit-identical to
/// `v` (0.3 as "0.3", not "0.29999999999999999"). Plain notation ("400000", "0.003") for
/// magnitudes from 1e-5 to 1e16 unless scientific is much shorter; otherwise scientific ("1e-09",
/// "1e+10", "1e+300"). Infinities are "inf" / "-inf", NaN is "nan".
[[nodiscard]] std::string formatShortest(double v);

}  // namespace vantage
