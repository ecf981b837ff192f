#pragma once
// C3D, the binary format of optical motion capture (c3d.org): header, parameter section,
// point data. Intel, DEC (VAX) and MIPS processor formats; float and scaled-integer points;
// analog data skipped.
#include <map>
#include <string>
#include <vector>

#include "animkit/core/markers.h"

namespace animkit {

/// One parameter, decoded: strings for char arrays (one per column of a 2-D char array),
/// numbers otherwise.
struct C3dParameter {
  int type = 0;  ///< -1 char, 1 byte, 2 int16, 4 float
  std::vector<int> dimensions;
  std::vector<std::string> strings;  ///< char parameters
  std::vector<double> numbers;       ///< numeric parameters
};

struct C3dFile {
  char processor = 'I';  ///< 'I' Intel, 'D' DEC, 'M' MIPS
  int point_count = 0;
  int first_frame = 1, last_frame = 0;
  double scale = 1;  ///< POINT:SCALE (negative: float data)
  double rate = 0;
  int data_start_block = 0;                        ///< 1-based 512-byte block of the point data
  int analog_per_frame = 0;                        ///< analog values after each frame's points
  std::map<std::string, C3dParameter> parameters;  ///< "GROUP:NAME", upper case
  MarkerTrajectories markers;                      ///< in metres

  const C3dParameter* parameter(const std::string& group_colon_name) const;
};

/// Reads a C3D file. Errors name the file and the byte offset; a file holding fewer frames
/// than its header declares is read up to its end with a warning, as are units that disagree
/// with the data's magnitude.
C3dFile parse_c3d(const unsigned char* bytes, size_t size, const std::string& name);
C3dFile load_c3d(const std::string& path);

}  // namespace animkit
