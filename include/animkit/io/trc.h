#pragma once
// TRC, OpenSim's tab-separated marker format: reader and writer.
#include <string>

#include "animkit/core/markers.h"

namespace animkit {

/// Reads a TRC file: header lines (PathFileType, the DataRate… names and values, the marker
/// names, the X1 Y1 Z1 line), then one line per frame (Frame#, Time, x y z per marker; empty
/// cells are gaps). Positions are converted from the declared Units to metres. Errors name the
/// line (and the column where it matters).
MarkerTrajectories parse_trc(const char* text, size_t size, const std::string& name);
MarkerTrajectories load_trc(const std::string& path);

/// Writes a TRC file in millimetres (gaps as empty cells), temp file + rename.
void save_trc(const MarkerTrajectories& markers, const std::string& path);
std::string format_trc(const MarkerTrajectories& markers, const std::string& file_name);

}  // namespace animkit
