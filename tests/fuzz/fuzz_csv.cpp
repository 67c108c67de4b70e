// The CSV readers (DATA-FORMATS.md) on the same bytes: samples, GNSS fixes, estimates
// (with an extra column) and truth, every row read. A reader may only deliver rows or
// refuse the file with a csv::CsvError; any other exception, a crash or undefined
// behaviour is a finding.
#include <cstddef>
#include <cstdint>

#include "sensors/csv/estimates_csv.h"
#include "sensors/csv/gnss_csv.h"
#include "sensors/csv/samples_csv.h"
#include "sensors/csv/truth_csv.h"
#include "tests/fuzz/memory_file.h"

using namespace twinspin;

namespace {

/// Reads every row of the file with a Reader whose next() fills a Row.
template <class Reader, class Row, class... Args>
void read_all(const std::string& path, Args&&... args) {
  try {
    Reader reader(path, std::forward<Args>(args)...);
    Row row;
    while (reader.next(row)) {
    }
  } catch (const csv::CsvError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fuzz::MemoryFile file("fuzz.csv");
  file.write(data, size);
  read_all<csv::SamplesReader, SyncedSample>(file.path());
  read_all<csv::GnssReader, GnssFix>(file.path());
  read_all<csv::EstimatesReader, Estimate>(file.path(), std::vector<std::string>{"weight_0"});
  read_all<csv::TruthReader, TruthRow>(file.path());
  return 0;
}
