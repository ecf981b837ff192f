#pragma once
// OpenSim's table files (.mot motions, .sto storages): a header of `key=value` lines ended by
// "endheader" (the first line the table's name), a line of column labels beginning with
// "time", then one row of numbers per time, tab- or space-separated.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace animkit {

struct StorageTable {
  std::string name;               ///< the header's first line ("Coordinates" for an IK motion)
  bool in_degrees = false;        ///< inDegrees=yes: rotational columns are in degrees
  std::vector<std::string> labels;  ///< the columns after "time"
  std::vector<double> times;        ///< strictly increasing, finite
  Eigen::MatrixXd values;           ///< times × labels, finite
};

/// Throws InputError (file, "line N", problem) for a missing endheader or time column, a row
/// with another count of numbers than labels, a number that is not finite, times that do not
/// increase, or more cells than the file's bytes could hold.
StorageTable parse_storage(const char* text, size_t size, const std::string& file);
StorageTable load_storage(const std::string& path);

/// The table as OpenSim writes it (version=1, nRows, nColumns counting time, inDegrees), full
/// double precision: parse_storage gives it back unchanged.
std::string storage_text(const StorageTable& table);

}  // namespace animkit
