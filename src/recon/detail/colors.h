#pragma once
/// @file
/// A fixed palette to colour points by scan (the same in PLY files and in the viewer).

#include <array>
#include <cstdint>

namespace vantage::recon {

/// Colour of scan `index` (0-based), cycling through 10 distinct colours.
inline std::array<std::uint8_t, 3> scanColor(int index) {
  static constexpr std::array<std::array<std::uint8_t, 3>, 10> kPalette{{{31, 119, 180},
                                                                           {255, 127, 14},
                                                                           {44, 160, 44},
                                                                           {214, 39, 40},
                                                                           {148, 103, 189},
                                                                           {140, 86, 75},
                                                                           {227, 119, 194},
                                                                           {127, 127, 127},
                                                                           {188, 189, 34},
                                                                           {23, 190, 207}}};
  return kPalette[static_cast<std::size_t>(index < 0 ? 0 : index) % kPalette.size()];
}

}  // namespace vantage::recon
