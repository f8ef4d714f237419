// The program journal: read (only) at open, one fsync'd line per record.
#include "afeis/vehicle/journal.hpp"

#include <utility>

namespace afeis::vehicle {
namespace {

// The IDL's program_id is a string<96>: a longer id never came over DDS.
constexpr std::size_t kMaxIdLength = 96;

bool valid_id(const std::string& id) {
  if (id.empty() || id.size() > kMaxIdLength) return false;
  for (unsigned char c : id) {
    if (c <= ' ' || c == 0x7f) return false;  // no spaces, no control characters
  }
  return true;
}

std::string printable(const std::string& s) { return shown_bytes(s); }

// One line as record_*() writes it, "WORD ID", into `word` and `id`; or what
// is wrong with it, to follow "corrupt line 'LINE'" (", expected ..." when it
// is no record at all, ": WHAT" when one field is wrong).
Status parse_line(const std::string& line, std::string& word, std::string& id) {
  const std::size_t space = line.find(' ');
  word = line.substr(0, space);
  const std::size_t end = space == std::string::npos ? space : line.find(' ', space + 1);
  id = space == std::string::npos ? "" : line.substr(space + 1, end == std::string::npos ? end : end - space - 1);
  if ((word != "accepted" && word != "done") || id.empty()) return Error{", expected 'accepted ID' or 'done ID'"};
  if (end != std::string::npos) return Error{": trailing '" + printable(line.substr(end)) + "' after the program id"};
  if (!valid_id(id)) {
    return Error{": the program id '" + printable(id) + "' is not 1 to " + std::to_string(kMaxIdLength) +
                 " printable characters"};
  }
  return Status::Ok();
}

}  // namespace

Result<ProgramJournal> ProgramJournal::open(const std::string& path, FileSystem& fs) {
  auto lines = LineJournal::open(path, fs);
  if (!lines.ok()) return lines.error();
  ProgramJournal journal(std::move(*lines));
  std::size_t line_no = 0;
  for (const std::string& line : journal.lines_.lines()) {
    ++line_no;
    const std::string at = path + ":" + std::to_string(line_no) + ": ";
    std::string word, id;
    if (const Status parsed = parse_line(line, word, id); !parsed.ok()) {
      journal.skipped_.push_back(at + "corrupt line '" + printable(line) + "'" + parsed.message());
      continue;
    }
    if (Status s = journal.apply(word, id); !s.ok()) {
      // "done ID" whose "accepted ID" was lost: the program was run.
      if (word == "done" && !journal.seen(id)) {
        journal.done_.emplace(id, true);
        journal.accepted_.push_back(id);
        journal.skipped_.push_back(at + s.message() + " (a lost line): counted as accepted and done");
      } else {
        journal.skipped_.push_back(at + s.message());
      }
    }
  }
  return Result<ProgramJournal>(std::move(journal));
}

bool ProgramJournal::seen(const std::string& program_id) const { return done_.count(program_id) > 0; }

bool ProgramJournal::done(const std::string& program_id) const {
  auto it = done_.find(program_id);
  return it != done_.end() && it->second;
}

std::vector<std::string> ProgramJournal::unfinished() const {
  std::vector<std::string> out;
  for (const std::string& id : accepted_) {
    if (!done(id)) out.push_back(id);
  }
  return out;
}

Status ProgramJournal::record_accepted(const std::string& program_id) {
  if (!valid_id(program_id)) return Error{"journal " + path() + ": bad program id '" + printable(program_id) + "'"};
  if (seen(program_id)) return Error{"journal " + path() + ": program " + program_id + " was accepted before"};
  Status s = lines_.append("accepted " + program_id);
  if (!s.ok()) return s;
  return apply("accepted", program_id);
}

Status ProgramJournal::record_done(const std::string& program_id) {
  if (!valid_id(program_id)) return Error{"journal " + path() + ": bad program id '" + printable(program_id) + "'"};
  if (!seen(program_id)) return Error{"journal " + path() + ": program " + program_id + " was never accepted"};
  if (done(program_id)) return Error{"journal " + path() + ": program " + program_id + " is already done"};
  Status s = lines_.append("done " + program_id);
  if (!s.ok()) return s;
  return apply("done", program_id);
}

Status ProgramJournal::apply(const std::string& word, const std::string& id) {
  auto it = done_.find(id);
  if (word == "accepted") {
    if (it != done_.end()) return Error{"program " + id + " accepted twice"};
    done_.emplace(id, false);
    accepted_.push_back(id);
    return Status::Ok();
  }
  if (it == done_.end()) return Error{"'done " + id + "' before 'accepted " + id + "'"};
  if (it->second) return Error{"program " + id + " done twice"};
  it->second = true;
  return Status::Ok();
}

}  // namespace afeis::vehicle
