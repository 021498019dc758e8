// The run log (run/log_writer.h): lines written by its own thread in order, nothing allocated by
// the caller, a full ring drops and counts (and says so), journald's <N> prefixes when stdout is
// the journal ($JOURNAL_STREAM).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "run/log_writer.h"
#include "stereonav/hal/alloc_guard.h"

namespace stereonav::app {
namespace {

std::vector<std::string> lines_of(std::FILE* f) {
  std::rewind(f);
  std::vector<std::string> out;
  char buf[1024];
  while (std::fgets(buf, sizeof buf, f) != nullptr) {
    std::string s(buf);
    if (!s.empty() && s.back() == '\n') s.pop_back();
    out.push_back(s);
  }
  return out;
}

TEST(LogWriter, LinesFromTheCallerAreWrittenInOrderByTheWriterWithoutAllocating) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  LogWriter log(f);
  log.start();
  std::uint64_t allocations = 0;
  {
    hal::alloc_guard::Scope scope;
    char line[64];
    for (int i = 0; i < 200; ++i) {
      std::snprintf(line, sizeof line, "line %d", i);
      log.write(Severity::kInfo, line);
    }
    allocations = scope.allocations();
  }
  log.flush();
  log.stop();
  EXPECT_EQ(allocations, 0u);
  const std::vector<std::string> got = lines_of(f);
  ASSERT_EQ(got.size(), 200u);
  for (int i = 0; i < 200; ++i) EXPECT_EQ(got[static_cast<std::size_t>(i)], "line " + std::to_string(i));
  EXPECT_EQ(log.dropped(), 0u);
  std::fclose(f);
}

TEST(LogWriter, AFullRingDropsCountsAndSaysHowManyWereLost) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  // Fill the pipe first: the writer thread then blocks on its first line, as on a stalled terminal.
  std::string filler(4096, 'x');
  filler.back() = '\n';
  std::size_t prefilled = 0;
  const int flags = ::fcntl(fds[1], F_GETFL);
  ::fcntl(fds[1], F_SETFL, flags | O_NONBLOCK);
  while (::write(fds[1], filler.data(), filler.size()) > 0) prefilled += filler.size();
  ::fcntl(fds[1], F_SETFL, flags);
  std::FILE* w = ::fdopen(fds[1], "w");
  ASSERT_NE(w, nullptr);
  LogWriter log(w);
  log.start();
  const std::size_t n = LogWriter::kLines + 100;
  for (std::size_t i = 0; i < n; ++i) log.write(Severity::kInfo, ("queued " + std::to_string(i)).c_str());
  // The writer holds at most one line (blocked on it); the ring the rest.
  const std::uint64_t dropped = log.dropped();
  EXPECT_GE(dropped, n - LogWriter::kLines - 1);
  EXPECT_LE(dropped, n - LogWriter::kLines);
  std::string all;
  std::thread reader([&] {
    char buf[65536];
    for (ssize_t k; (k = ::read(fds[0], buf, sizeof buf)) > 0;) all.append(buf, static_cast<std::size_t>(k));
  });
  log.flush();
  log.stop();
  std::fclose(w);
  reader.join();
  ::close(fds[0]);
  EXPECT_EQ(all.size() > prefilled, true);
  const std::string rest = all.substr(prefilled);
  EXPECT_NE(rest.find("log: " + std::to_string(dropped) + " line(s) dropped"), std::string::npos) << rest.substr(0, 400);
  EXPECT_NE(rest.find("queued 0\n"), std::string::npos);
  EXPECT_EQ(log.written(), n - dropped + 1);  // the lines kept, and the note
}

TEST(LogWriter, JournalPrefixesArePrioritiesWhenStdoutIsTheJournal) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  LogWriter log(f);
  struct stat st {};
  ASSERT_EQ(::fstat(::fileno(f), &st), 0);
  const std::string ours = std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
  ::setenv("JOURNAL_STREAM", ours.c_str(), 1);
  EXPECT_TRUE(log.journal_from_environment());
  ::setenv("JOURNAL_STREAM", "1:2", 1);  // another stream (stdout redirected elsewhere)
  EXPECT_FALSE(log.journal_from_environment());
  ::unsetenv("JOURNAL_STREAM");
  EXPECT_FALSE(log.journal_from_environment());
  log.set_journal(true);
  log.write(Severity::kInfo, "init done");
  log.write(Severity::kError, "state RUNNING -> FAULT");
  log.write(Severity::kWarning, "WARNING: realtime");
  log.set_journal(false);
  log.write(Severity::kInfo, "plain");
  const std::vector<std::string> got = lines_of(f);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0], "<6>init done");
  EXPECT_EQ(got[1], "<3>state RUNNING -> FAULT");
  EXPECT_EQ(got[2], "<4>WARNING: realtime");
  EXPECT_EQ(got[3], "plain");
  std::fclose(f);
}

}  // namespace
}  // namespace stereonav::app
