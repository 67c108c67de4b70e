// The CSV core of the interchange formats (DATA-FORMATS.md): a streaming reader that
// matches columns by header name, a buffered writer, strict number parsing and the
// errors that name file, line and column.
//
// The dialect: comma separated, '.' decimal point, no quoting. A line whose first
// character is '#' is a comment, empty lines are skipped, a trailing '\r' (CRLF files)
// and a leading UTF-8 byte-order mark are dropped, spaces and tabs around a field are
// ignored. The first line that is neither a comment nor empty is the header. Every
// data row must have as many fields as the header. Line numbers are 1-based physical
// line numbers of the file, comment lines included. A line longer than kMaxLineBytes is
// an error.
#pragma once

#include <cstddef>
#include <cstdio>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace twinspin::csv {

/// Longest line a CsvReader takes, bytes (an estimates row with a bank of 32 is ~3 KiB).
inline constexpr std::size_t kMaxLineBytes = 1 << 20;

/// A malformed input file (CSV or YAML). what() reads
/// `FILE:LINE: column 'NAME': MESSAGE` (the `LINE:` part is left out when line() == 0,
/// i.e. the problem concerns the whole file; the column part when field() is empty).
class FormatError : public std::runtime_error {
 public:
  /// field_kind: how what() introduces the field ("column" for CSV, "key" for YAML).
  FormatError(std::string file, std::size_t line, std::string field, std::string message,
              std::string_view field_kind = "column");

  const std::string& file() const noexcept { return file_; }
  /// 1-based line number; 0 when the error is not about one line (e.g. cannot open).
  std::size_t line() const noexcept { return line_; }
  /// Name of the column (CSV) or key (YAML) at fault; empty when none.
  const std::string& field() const noexcept { return field_; }
  /// The bare message, without file, line and field.
  const std::string& message() const noexcept { return message_; }

 private:
  std::string file_;
  std::size_t line_;
  std::string field_;
  std::string message_;
};

/// Error in a CSV file. column() is the header name of the column at fault (or empty).
class CsvError : public FormatError {
 public:
  CsvError(std::string file, std::size_t line, std::string column, std::string message)
      : FormatError(std::move(file), line, std::move(column), std::move(message), "column") {}
  const std::string& column() const noexcept { return field(); }
};

/// Strict number parsing with std::from_chars: the whole text (spaces and tabs around it
/// ignored, one leading '+' allowed) must be a decimal floating-point number. "nan"
/// (any case, optionally signed) is accepted only when allow_nan; infinities never.
/// Returns nullopt when the text is not such a number; *why gets a short reason.
std::optional<double> parse_double(std::string_view text, bool allow_nan = false, std::string* why = nullptr);

/// Text of a double that reads back bit-exactly (std::to_chars shortest round trip);
/// every NaN is written "nan".
std::string format_double(double v);

/// Remove spaces and tabs at both ends.
std::string_view trim(std::string_view s);

/// One comment line: its line number and the text after '#', trimmed.
struct Comment {
  std::size_t line = 0;
  std::string text;
};

/// One data row of a CsvReader. Field indices are the header's column indices.
class Row {
 public:
  std::size_t line() const noexcept { return line_; }
  std::size_t size() const noexcept { return fields_.size(); }
  /// The trimmed text of field i (i < size()).
  std::string_view field(std::size_t i) const {
    const auto& [begin, length] = fields_[i];
    return std::string_view(text_).substr(begin, length);
  }

 private:
  friend class CsvReader;
  std::string text_;
  std::vector<std::pair<std::size_t, std::size_t>> fields_;  // offset, length into text_
  std::size_t line_ = 0;
};

/// Streaming reader: the constructor reads up to the header (and any comments before the
/// first data row); next() then delivers one row at a time.
class CsvReader {
 public:
  /// time_column: a column that is required, must be a finite number and must strictly
  /// increase from row to row (checked by next()); empty for no such column.
  explicit CsvReader(std::string path, std::string time_column = "t");

  const std::string& path() const noexcept { return path_; }
  /// Header names in file order.
  const std::vector<std::string>& columns() const noexcept { return columns_; }
  /// Line number of the header.
  std::size_t header_line() const noexcept { return header_line_; }
  /// Comment lines before the first data row. Later comment lines are skipped, not kept.
  const std::vector<Comment>& comments() const noexcept { return comments_; }

  /// Index of the column with this header name, if present.
  std::optional<std::size_t> find(std::string_view name) const;
  /// Index of a required column; CsvError at the header line naming it when missing.
  std::size_t require(std::string_view name) const;

  /// Next data row into row; false at the end of the file. Throws CsvError on a wrong
  /// field count or, for the time column, a bad or non-increasing time.
  bool next(Row& row);

  /// Field col of row as a finite number; CsvError naming line and column otherwise.
  double number(const Row& row, std::size_t col) const;
  /// As number(), but "nan" is accepted (for optional quantities).
  double number_or_nan(const Row& row, std::size_t col) const;

  /// Throw a CsvError about field col of row.
  [[noreturn]] void fail(const Row& row, std::size_t col, const std::string& message) const;
  /// Throw a CsvError about a line (column may be empty).
  [[noreturn]] void fail(std::size_t line, std::string column, const std::string& message) const;

 private:
  bool read_line(std::string& line);
  bool read_data_line(std::string& line);
  static void split(Row& row);

  std::string path_;
  std::string time_column_;
  std::ifstream in_;
  std::size_t line_no_ = 0;
  std::size_t header_line_ = 0;
  std::vector<std::string> columns_;
  std::vector<Comment> comments_;
  std::optional<std::size_t> time_index_;
  std::optional<double> last_time_;
  std::string pending_;  // first data line, read ahead while collecting comments
  std::size_t pending_line_ = 0;
  bool has_pending_ = false;
};

/// Buffered writer: comments and header at construction, then rows field by field.
/// Numbers are written with format_double (bit-exact round trip).
class CsvWriter {
 public:
  /// Throws CsvError (line 0) when the file cannot be opened. comments are written as
  /// "# <text>" lines before the header.
  CsvWriter(std::string path, std::vector<std::string> columns, const std::vector<std::string>& comments = {});
  ~CsvWriter();  // flushes and closes; errors there are lost, call close() to see them
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  /// The time field: must be finite and strictly greater than the previous row's
  /// (CsvError naming the line it would be written to and column 't' otherwise).
  void time(double t);
  void number(double v);
  /// A text field; must not contain ',', '"', '\r' or '\n' (std::invalid_argument).
  void text(std::string_view s);
  /// Ends the row; std::logic_error when the number of fields is not the header's.
  void end_row();
  /// Flush and close; CsvError (line 0) on a write error. Idempotent.
  void close();

  const std::string& path() const noexcept { return path_; }
  /// Line number the next row will get.
  std::size_t next_line() const noexcept { return line_no_ + 1; }

 private:
  void separator();
  void flush_if_full();
  void flush();

  std::string path_;
  std::vector<std::string> columns_;
  std::FILE* file_ = nullptr;
  std::string buffer_;
  std::size_t fields_in_row_ = 0;
  std::size_t line_no_ = 0;
  std::optional<double> last_time_;
};

}  // namespace twinspin::csv
