// The semi-global matcher's buffer layout, shared by init's sizing (sgm_matcher.cpp) and the
// passes that walk the buffers (sgm_paths.cpp); not part of the public sgm_matcher.h.
#pragma once

namespace stereonav::stereo::sgm {

constexpr int kPad = 4;      // census half-width
constexpr int kSlotOff = 8;  // a path buffer slot: [sentinel at 7][nd values from 8][sentinel at 8 + nd]
// Row pass: rows handed to the threads in blocks of this many (one hand-off per block: the paths
// from above of block k + 1 wait for block k's last row).
constexpr int kRowBlock = 2;
// Slack before and after the byte buffers of the 4-path route: the kernels read one byte either
// side of a path (and ignore it).
constexpr int kPadBytes = 64;

}  // namespace stereonav::stereo::sgm
