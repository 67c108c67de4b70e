#include "sensors/csv/csv_table.h"

#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <system_error>
#include <unordered_set>

namespace twinspin::csv {

namespace {

std::string compose_what(const std::string& file, std::size_t line, const std::string& field,
                         const std::string& message, std::string_view field_kind) {
  std::string s = file;
  if (line > 0) {
    s += ':';
    s += std::to_string(line);
  }
  s += ": ";
  if (!field.empty()) {
    s += field_kind;
    s += " '";
    s += field;
    s += "': ";
  }
  s += message;
  return s;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const char x = (a[i] >= 'A' && a[i] <= 'Z') ? static_cast<char>(a[i] - 'A' + 'a') : a[i];
    if (x != b[i]) return false;
  }
  return true;
}

std::string quoted(std::string_view s) {
  std::string q = "\"";
  q += s;
  q += '"';
  return q;
}

constexpr std::size_t kWriteBuffer = 1 << 16;

}  // namespace

// ---- errors ----------------------------------------------------------------------------

FormatError::FormatError(std::string file, std::size_t line, std::string field, std::string message,
                         std::string_view field_kind)
    : std::runtime_error(compose_what(file, line, field, message, field_kind)),
      file_(std::move(file)),
      line_(line),
      field_(std::move(field)),
      message_(std::move(message)) {}

// ---- numbers ---------------------------------------------------------------------------

std::string_view trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t')) --e;
  return s.substr(b, e - b);
}

std::optional<double> parse_double(std::string_view text, bool allow_nan, std::string* why) {
  auto reject = [why](const char* reason) -> std::optional<double> {
    if (why != nullptr) *why = reason;
    return std::nullopt;
  };
  std::string_view s = trim(text);
  if (s.empty()) return reject("empty field");
  {
    std::string_view unsigned_part = s;
    if (unsigned_part.front() == '+' || unsigned_part.front() == '-') unsigned_part.remove_prefix(1);
    if (iequals(unsigned_part, "nan")) {
      if (!allow_nan) return reject("nan not allowed here");
      return std::nan("");
    }
  }
  if (s.front() == '+') {
    s.remove_prefix(1);
    if (s.empty() || s.front() == '-' || s.front() == '+') return reject("not a number");
  }
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec == std::errc::result_out_of_range) return reject("number out of range");
  if (ec != std::errc() || ptr != s.data() + s.size()) return reject("not a number");
  if (std::isnan(v)) return reject("not a number");  // "nan(...)" forms
  if (std::isinf(v)) return reject("infinite value not allowed");
  return v;
}

std::string format_double(double v) {
  if (std::isnan(v)) return "nan";
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), r.ptr);
}

// ---- reader ----------------------------------------------------------------------------

CsvReader::CsvReader(std::string path, std::string time_column)
    : path_(std::move(path)), time_column_(std::move(time_column)) {
  in_.open(path_, std::ios::in | std::ios::binary);
  if (!in_) throw CsvError(path_, 0, "", std::string("cannot open: ") + std::strerror(errno));

  // Preamble comments and the header.
  std::string line;
  bool have_header = false;
  while (read_line(line)) {
    const std::string_view v = line;
    if (trim(v).empty()) continue;
    if (v.front() == '#') {
      comments_.push_back({line_no_, std::string(trim(v.substr(1)))});
      continue;
    }
    have_header = true;
    break;
  }
  if (!have_header) throw CsvError(path_, line_no_ == 0 ? 1 : line_no_, "", "no header line");
  header_line_ = line_no_;

  std::unordered_set<std::string> seen;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = line.find(',', begin);
    const std::size_t end = comma == std::string::npos ? line.size() : comma;
    std::string name(trim(std::string_view(line).substr(begin, end - begin)));
    if (!name.empty() && !seen.insert(name).second)
      throw CsvError(path_, header_line_, name, "duplicate column in header");
    columns_.push_back(std::move(name));
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  if (!time_column_.empty()) time_index_ = require(time_column_);

  // Comments between the header and the first data row; keep that row for next().
  while (read_line(pending_)) {
    const std::string_view v = pending_;
    if (trim(v).empty()) continue;
    if (v.front() == '#') {
      comments_.push_back({line_no_, std::string(trim(v.substr(1)))});
      continue;
    }
    has_pending_ = true;
    pending_line_ = line_no_;
    break;
  }
}

bool CsvReader::read_line(std::string& line) {
  // In chunks, up to kMaxLineBytes: a longer line (a file without line breaks) fails
  // instead of filling the memory.
  line.clear();
  std::array<char, 4096> chunk;
  for (bool first = true;; first = false) {
    in_.getline(chunk.data(), chunk.size());
    const auto extracted = static_cast<std::size_t>(in_.gcount());
    if (in_.bad()) throw CsvError(path_, line_no_ + 1, "", "read error");
    bool more = false;
    if (!in_.fail()) {
      // The '\n' was extracted, not stored, unless the last line ends without one.
      line.append(chunk.data(), in_.eof() ? extracted : extracted - 1);
    } else if (extracted == chunk.size() - 1) {
      line.append(chunk.data(), extracted);  // the chunk is full: the line goes on
      in_.clear();
      more = true;
    } else if (first) {
      return false;  // nothing left: the end of the file
    }                // else the file ends right after a full chunk: the line is complete
    if (line.size() > kMaxLineBytes)
      throw CsvError(path_, line_no_ + 1, "", "line longer than " + std::to_string(kMaxLineBytes) + " bytes");
    if (!more) break;
  }
  ++line_no_;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line_no_ == 1 && line.size() >= 3 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);
  return true;
}

bool CsvReader::read_data_line(std::string& line) {
  while (read_line(line)) {
    const std::string_view v = line;
    if (v.empty() || v.front() == '#' || trim(v).empty()) continue;
    return true;
  }
  return false;
}

std::optional<std::size_t> CsvReader::find(std::string_view name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i)
    if (columns_[i] == name) return i;
  return std::nullopt;
}

std::size_t CsvReader::require(std::string_view name) const {
  if (const auto i = find(name)) return *i;
  throw CsvError(path_, header_line_, std::string(name), "required column missing from the header");
}

void CsvReader::split(Row& row) {
  row.fields_.clear();
  const std::string& s = row.text_;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = s.find(',', begin);
    const std::size_t end = comma == std::string::npos ? s.size() : comma;
    std::size_t b = begin, e = end;
    while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
    while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t')) --e;
    row.fields_.emplace_back(b, e - b);
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
}

bool CsvReader::next(Row& row) {
  if (has_pending_) {
    row.text_.swap(pending_);
    row.line_ = pending_line_;
    has_pending_ = false;
    pending_.clear();
  } else {
    if (!read_data_line(row.text_)) return false;
    row.line_ = line_no_;
  }
  split(row);
  if (row.fields_.size() != columns_.size()) {
    fail(row.line_, "",
         "expected " + std::to_string(columns_.size()) + " fields (as in the header), found " +
             std::to_string(row.fields_.size()));
  }
  if (time_index_) {
    const double t = number(row, *time_index_);
    if (last_time_ && !(t > *last_time_)) {
      fail(row, *time_index_, "time does not increase: " + format_double(t) + " after " + format_double(*last_time_));
    }
    last_time_ = t;
  }
  return true;
}

double CsvReader::number(const Row& row, std::size_t col) const {
  std::string why;
  if (const auto v = parse_double(row.field(col), false, &why)) return *v;
  fail(row, col, why + ": " + quoted(row.field(col)));
}

double CsvReader::number_or_nan(const Row& row, std::size_t col) const {
  std::string why;
  if (const auto v = parse_double(row.field(col), true, &why)) return *v;
  fail(row, col, why + ": " + quoted(row.field(col)));
}

void CsvReader::fail(const Row& row, std::size_t col, const std::string& message) const {
  throw CsvError(path_, row.line(), col < columns_.size() ? columns_[col] : std::string(), message);
}

void CsvReader::fail(std::size_t line, std::string column, const std::string& message) const {
  throw CsvError(path_, line, std::move(column), message);
}

// ---- writer ----------------------------------------------------------------------------

CsvWriter::CsvWriter(std::string path, std::vector<std::string> columns, const std::vector<std::string>& comments)
    : path_(std::move(path)), columns_(std::move(columns)), file_(std::fopen(path_.c_str(), "wb")) {
  if (file_ == nullptr) throw CsvError(path_, 0, "", std::string("cannot open for writing: ") + std::strerror(errno));
  buffer_.reserve(kWriteBuffer + 4096);
  for (const auto& c : comments) {
    buffer_ += "# ";
    buffer_ += c;
    buffer_ += '\n';
    ++line_no_;
  }
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    if (i > 0) buffer_ += ',';
    buffer_ += columns_[i];
  }
  buffer_ += '\n';
  ++line_no_;
}

CsvWriter::~CsvWriter() {
  try {
    close();
  } catch (...) {
    // Destructors must not throw; close() explicitly to see write errors.
  }
}

void CsvWriter::separator() {
  if (fields_in_row_ > 0) buffer_ += ',';
  ++fields_in_row_;
}

void CsvWriter::time(double t) {
  if (!std::isfinite(t) || (last_time_ && !(t > *last_time_))) {
    throw CsvError(path_, next_line(), columns_.empty() ? std::string() : columns_.front(),
                   "time must be finite and strictly increasing: " + format_double(t) +
                       (last_time_ ? " after " + format_double(*last_time_) : std::string()));
  }
  last_time_ = t;
  number(t);
}

void CsvWriter::number(double v) {
  separator();
  if (std::isnan(v)) {
    buffer_ += "nan";
    return;
  }
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  buffer_.append(buf.data(), r.ptr);
}

void CsvWriter::text(std::string_view s) {
  if (s.find_first_of(",\"\r\n") != std::string_view::npos) {
    throw std::invalid_argument("CSV text field must not contain , \" or a line break: " + std::string(s));
  }
  separator();
  buffer_ += s;
}

void CsvWriter::end_row() {
  if (fields_in_row_ != columns_.size()) {
    throw std::logic_error(path_ + ": row has " + std::to_string(fields_in_row_) + " fields, header has " +
                           std::to_string(columns_.size()));
  }
  buffer_ += '\n';
  fields_in_row_ = 0;
  ++line_no_;
  flush_if_full();
}

void CsvWriter::flush_if_full() {
  if (buffer_.size() >= kWriteBuffer) flush();
}

void CsvWriter::flush() {
  if (file_ == nullptr || buffer_.empty()) return;
  const std::size_t size = buffer_.size();
  const std::size_t n = std::fwrite(buffer_.data(), 1, size, file_);
  buffer_.clear();
  if (n != size) throw CsvError(path_, 0, "", std::string("write error: ") + std::strerror(errno));
}

void CsvWriter::close() {
  if (file_ == nullptr) return;
  std::FILE* f = file_;
  try {
    flush();
  } catch (...) {
    file_ = nullptr;
    std::fclose(f);
    throw;
  }
  file_ = nullptr;
  if (std::fclose(f) != 0) throw CsvError(path_, 0, "", std::string("write error on close: ") + std::strerror(errno));
}

}  // namespace twinspin::csv
