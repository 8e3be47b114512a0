// Command-line values with a parser of their own, all read from the same text: the grid
// (core/grid_spec.h: parse_grid, "x0,y0,width_m,height_m,res"), the stance
// (planner/footstep.h: parse_stance, "x,y,theta[,left|right]") and the chessboard
// (calib/chessboard.h: parse_board, "COLSxROWS").
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "stepmap/calib/chessboard.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/planner/footstep.h"
#include "stepmap/tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = stepmap::fuzz::as_text(data, size);
  stepmap::fuzz::consume(stepmap::parse_grid(text));
  stepmap::fuzz::consume(stepmap::planner::parse_stance(text, 0.19));  // HRP-2's stance width
  stepmap::fuzz::consume(stepmap::calib::parse_board(text, 0.025));
  return 0;
}
