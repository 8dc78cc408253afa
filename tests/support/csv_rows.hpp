#pragma once
// The numeric rows of a CSV file that a run writes (trajectory.csv), its header line skipped.
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace tidewatch::testing {

inline std::vector<std::vector<double>> read_csv_rows(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace tidewatch::testing
