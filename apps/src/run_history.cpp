#include "run_history.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "campaign_internal.hpp"
#include "flctune/base/json_integer.hpp"

namespace flctune::apps::internal {

namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const fs::path& file, const std::string& what, int error) {
  throw std::runtime_error(file.string() + ": " + what + " (" + std::strerror(error) + ")");
}

std::string LogLine(const LogRow& r, int incumbent) {
  return nlohmann::json::array({"log", r.generation, r.evaluations, opt::EncodeDouble(r.best),
                                opt::EncodeDouble(r.mean), opt::EncodeDouble(r.std), opt::EncodeDouble(r.validation),
                                opt::EncodeDouble(r.elapsed_s), incumbent})
             .dump() +
         "\n";
}

std::string IncumbentLine(const std::vector<double>& genome) {
  return nlohmann::json::array({"incumbent", opt::EncodeDoubles(genome)}).dump() + "\n";
}

std::string IslandLine(const IslandRow& r) {
  return nlohmann::json::array({"island", r.generation, r.island, r.evaluations, opt::EncodeDouble(r.best),
                                opt::EncodeDouble(r.mean), opt::EncodeDouble(r.std), opt::EncodeDouble(r.diversity)})
             .dump() +
         "\n";
}

std::string MigrationLine(const MigrationRow& r) {
  return nlohmann::json::array({"migration", r.generation, r.island, r.sources, r.received, r.accepted,
                                opt::EncodeDouble(r.best_received)})
             .dump() +
         "\n";
}

std::string GenerationLine(const opt::GenerationRecord& r) {
  return nlohmann::json::array({"generation", r.generation, opt::EncodeDouble(r.best_f), opt::EncodeDouble(r.mean_f),
                                opt::EncodeDouble(r.std_f), opt::EncodeDouble(r.diversity), r.evaluations,
                                r.nonfinite_evaluations, opt::EncodeDouble(r.elapsed_s)})
             .dump() +
         "\n";
}

double Hex(const nlohmann::json& j) { return opt::DecodeDouble(j.get<std::string>()); }

}  // namespace

nlohmann::json HistoryMark::ToJson() const {
  return {{"bytes", bytes},         {"fnv1a64", opt::FormatFnv1a64(hash)}, {"log", log_rows},
          {"incumbents", incumbents}, {"island_log", island_rows},           {"migrations", migrations},
          {"generations", generations}};
}

HistoryMark HistoryMark::FromJson(const nlohmann::json& j) {
  HistoryMark m;
  m.bytes = JsonInteger<std::uint64_t>(j.at("bytes"));
  const std::string hash = j.at("fnv1a64").get<std::string>();
  char* end = nullptr;
  if (hash.size() != 24 || hash.rfind("fnv1a64:", 0) != 0) throw std::runtime_error("history: bad fnv1a64");
  m.hash = std::strtoull(hash.c_str() + 8, &end, 16);
  if (end != hash.c_str() + hash.size()) throw std::runtime_error("history: bad fnv1a64");
  m.log_rows = JsonInteger<std::size_t>(j.at("log"));
  m.incumbents = JsonInteger<std::size_t>(j.at("incumbents"));
  m.island_rows = JsonInteger<std::size_t>(j.at("island_log"));
  m.migrations = JsonInteger<std::size_t>(j.at("migrations"));
  m.generations = JsonInteger<std::size_t>(j.at("generations"));
  return m;
}

void AppendHistory(const fs::path& dir, Bookkeeping& book, const std::vector<opt::GenerationRecord>& generations) {
  HistoryMark next = book.history;
  std::string text;
  const std::size_t complete_rows = book.finished ? book.log.size() : (book.log.empty() ? 0 : book.log.size() - 1);
  for (; next.incumbents < book.incumbents.size(); ++next.incumbents) {
    text += IncumbentLine(book.incumbents[next.incumbents]);
  }
  for (; next.log_rows < complete_rows; ++next.log_rows) {
    const std::size_t r = next.log_rows;
    text += LogLine(book.log[r], r < book.row_incumbent.size() ? book.row_incumbent[r] : -1);
  }
  for (; next.island_rows < book.island_log.size(); ++next.island_rows) {
    text += IslandLine(book.island_log[next.island_rows]);
  }
  for (; next.migrations < book.migrations.size(); ++next.migrations) {
    text += MigrationLine(book.migrations[next.migrations]);
  }
  const std::size_t complete_generations =
      book.finished ? generations.size() : (generations.empty() ? 0 : generations.size() - 1);
  for (; next.generations < complete_generations; ++next.generations) {
    text += GenerationLine(generations[next.generations]);
  }
  const fs::path file = dir / kHistoryFile;
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) Fail(file, "cannot open", errno);
  // What follows the mark is from generations after the last checkpoint (a
  // killed process's, or a failed append's): cut it before appending.
  if (::ftruncate(fd, static_cast<off_t>(book.history.bytes)) != 0 ||
      ::lseek(fd, static_cast<off_t>(book.history.bytes), SEEK_SET) < 0) {
    const int e = errno;
    ::close(fd);
    Fail(file, "cannot cut back to " + std::to_string(book.history.bytes) + " bytes", e);
  }
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(fd);
      Fail(file, "write failed", e);
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const int e = errno;
    ::close(fd);
    Fail(file, "fsync failed", e);
  }
  if (::close(fd) != 0) Fail(file, "close failed", errno);
  next.bytes += text.size();
  next.hash = opt::Fnv1a64(text.data(), text.size(), next.hash);
  book.history = next;
}

void ReadHistory(const fs::path& dir, Bookkeeping& book) {
  const HistoryMark& mark = book.history;
  const fs::path file = dir / kHistoryFile;
  if (mark.bytes == 0) return;  // nothing written yet, or a version-1 checkpoint that holds everything
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw std::runtime_error(file.string() + ": cannot open the run's history, which checkpoint.json names (" +
                             std::to_string(mark.bytes) + " bytes)");
  }
  Bookkeeping h;  // the file's records, in order
  std::vector<int> row_incumbent;
  std::uint64_t bytes = 0;
  std::uint64_t hash = opt::kFnv1a64Basis;
  std::string line;
  int line_number = 0;
  while (bytes < mark.bytes && std::getline(in, line)) {
    ++line_number;
    const std::string here = file.string() + ":" + std::to_string(line_number) + ": ";
    const bool complete = !in.eof();  // getline stopped at a '\n'
    bytes += line.size() + (complete ? 1 : 0);
    if (bytes > mark.bytes || !complete) break;  // the mark falls inside this line: caught below
    hash = opt::Fnv1a64(line.data(), line.size(), hash);
    hash = opt::Fnv1a64("\n", 1, hash);
    try {
      const nlohmann::json r = nlohmann::json::parse(line);
      const std::string kind = r.at(0).get<std::string>();
      if (kind == "log") {
        h.log.push_back(LogRow{JsonInteger<int>(r.at(1)), JsonInteger<std::uint64_t>(r.at(2)), Hex(r.at(3)), Hex(r.at(4)),
                               Hex(r.at(5)), Hex(r.at(6)), Hex(r.at(7))});
        const int k = JsonInteger<int>(r.at(8));
        if (k >= 0) row_incumbent.push_back(k);
      } else if (kind == "incumbent") {
        h.incumbents.push_back(opt::DecodeDoubles(r.at(1), "incumbent"));
      } else if (kind == "island") {
        h.island_log.push_back(IslandRow{JsonInteger<int>(r.at(1)), JsonInteger<int>(r.at(2)), JsonInteger<std::uint64_t>(r.at(3)),
                                         Hex(r.at(4)), Hex(r.at(5)), Hex(r.at(6)), Hex(r.at(7))});
      } else if (kind == "generation") {
        h.earlier_generations.push_back(opt::GenerationRecord{
            JsonInteger<int>(r.at(1)), Hex(r.at(2)), Hex(r.at(3)), Hex(r.at(4)), Hex(r.at(5)), JsonInteger<std::uint64_t>(r.at(6)),
            JsonInteger<std::uint64_t>(r.at(7)), Hex(r.at(8))});
      } else if (kind == "migration") {
        h.migrations.push_back(MigrationRow{JsonInteger<int>(r.at(1)), JsonInteger<int>(r.at(2)), JsonIntegers<int>(r.at(3)),
                                            JsonInteger<int>(r.at(4)), JsonInteger<int>(r.at(5)), Hex(r.at(6))});
      } else {
        throw std::runtime_error("unknown record '" + kind + "'");
      }
    } catch (const std::exception& e) {
      throw std::runtime_error(here + "not a history record (" + e.what() + ")");
    }
  }
  if (bytes != mark.bytes) {
    throw std::runtime_error(file.string() + ": does not begin with the " + std::to_string(mark.bytes) +
                             " bytes of whole lines checkpoint.json names (the file was cut or replaced)");
  }
  if (hash != mark.hash) {
    throw std::runtime_error(file.string() +
                             ": checksum mismatch (the file was changed or damaged after it was written)");
  }
  if (h.log.size() != mark.log_rows || h.incumbents.size() != mark.incumbents ||
      h.island_log.size() != mark.island_rows || h.migrations.size() != mark.migrations ||
      h.earlier_generations.size() != mark.generations) {
    throw std::runtime_error(file.string() + ": holds other records than checkpoint.json counts");
  }
  h.log.insert(h.log.end(), book.log.begin(), book.log.end());
  h.incumbents.insert(h.incumbents.end(), book.incumbents.begin(), book.incumbents.end());
  row_incumbent.insert(row_incumbent.end(), book.row_incumbent.begin(), book.row_incumbent.end());
  h.island_log.insert(h.island_log.end(), book.island_log.begin(), book.island_log.end());
  h.migrations.insert(h.migrations.end(), book.migrations.begin(), book.migrations.end());
  for (int k : row_incumbent) {
    if (k < 0 || static_cast<std::size_t>(k) >= h.incumbents.size()) {
      throw std::runtime_error(file.string() + ": a log row names incumbent " + std::to_string(k) + " of " +
                               std::to_string(h.incumbents.size()));
    }
  }
  book.log = std::move(h.log);
  book.incumbents = std::move(h.incumbents);
  book.row_incumbent = std::move(row_incumbent);
  book.island_log = std::move(h.island_log);
  book.migrations = std::move(h.migrations);
  book.earlier_generations = std::move(h.earlier_generations);
}

}  // namespace flctune::apps::internal
