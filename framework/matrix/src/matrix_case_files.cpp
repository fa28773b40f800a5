// Scenario matrices, part 3b: the files of one case. What a case depends on (its input hash),
// writing its folder with each file's size and hash, and telling a whole folder of the same case
// and inputs (which --resume keeps) from a stale or damaged one.
#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <hevsim/files.hpp>
#include <hevsim/limits.hpp>

#include "kernel/output.hpp"
#include "kernel/paths.hpp"
#include "kernel/yaml_io.hpp"
#include "matrix_parts.hpp"

namespace fs = std::filesystem;

namespace hevsim::matrix {

using namespace kernel;  // the kernel's run API (a private header or a source file only)
namespace {

std::string hex16(std::uint64_t h) {
  char b[24];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

/// Content hash and size of a regular file, read in pieces (a time series may be large); false
/// when it is not one.
bool hash_file(const fs::path& p, std::string& hash, std::uintmax_t& bytes) {
  std::error_code ec;
  if (fs::symlink_status(p, ec).type() != fs::file_type::regular) return false;
  const int fd = ::open(p.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return false;
  std::uint64_t h = 14695981039346656037ull;
  bytes = 0;
  char buf[1 << 16];
  ssize_t n;
  while ((n = ::read(fd, buf, sizeof buf)) > 0) {
    h = fnv1a64(buf, static_cast<std::size_t>(n), h);
    bytes += static_cast<std::uintmax_t>(n);
  }
  ::close(fd);
  if (n < 0) return false;
  hash = hex16(h);
  return true;
}

/// The data files a resolved section names (its path parameters, and those of nested sections).
void data_files(const Value& section, const Registry& reg, std::vector<std::string>& out) {
  if (!section.is_map()) return;
  const Value* t = section.find("type");
  const TypeInfo* ti = t && t->is_scalar() ? reg.find(t->text()) : nullptr;
  if (!ti) return;
  for (const auto& p : ti->spec.params()) {
    const Value* v = section.find(p.key);
    if (!v) continue;
    if (p.kind == ParamKind::path && v->is_scalar()) out.push_back(v->text());
    if (p.kind == ParamKind::section) data_files(*v, reg, out);
    if (p.kind == ParamKind::section_list && v->is_sequence())
      for (const auto& it : v->items()) data_files(it, reg, out);
  }
}

const char* const kCaseFiles[] = {"scenario.resolved.yaml", "timeseries.csv", "summary.json"};

}  // namespace

/// What a case's results depend on: its resolved scenario (extended files merged in) and the
/// content of every data file it names. Recorded in case.json; --resume reruns on a change.
std::string input_hash(const Value& resolved, const Registry& reg) {
  const std::string text = emit_yaml(resolved);
  std::uint64_t h = fnv1a64(text.data(), text.size());
  std::vector<std::string> files;
  for (const auto& e : resolved.entries()) {
    if (e.value.is_map()) data_files(e.value, reg, files);
    if (e.value.is_sequence())
      for (const auto& it : e.value.items()) data_files(it, reg, files);
  }
  for (const auto& f : files) {
    std::string content, err;
    h = fnv1a64(f.data(), f.size() + 1, h);  // the name and its terminating NUL
    if (read_regular_file(f, limits::kDataFileBytes, "data files", content, err))
      h = fnv1a64(content.data(), content.size(), h);
    else
      h = fnv1a64(err.data(), err.size(), h);
  }
  return hex16(h);
}

void write_case(const fs::path& dir, const MatrixCase& c, CaseOutput& o, const std::string& in_hash) {
  RunFolder& folder = *o.folder;
  // The probe case ran before the output folder existed: its files were kept until now.
  if (!folder.placed()) folder.place(dir.string(), true);
  Json files = Json::object();
  const auto& facts = folder.files();
  for (const char* name : kCaseFiles) {
    Json f = Json::object();
    auto it = facts.find(name);
    f["bytes"] = static_cast<unsigned long long>(it == facts.end() ? 0 : it->second.bytes);
    f["fnv1a64"] = hex16(it == facts.end() ? 0 : it->second.fnv1a64);
    files[name] = f;
  }
  Json cj = Json::object();
  cj["id"] = c.id;
  cj["base"] = c.base;
  cj["overrides"] = overrides_json(c);
  cj["input_hash"] = in_hash;
  cj["files"] = files;
  cj["seconds"] = o.seconds;
  folder.write("case.json", cj.dump(2));
  folder.commit();
}

/// A case folder --resume may keep: a hevsim output of this case, with these inputs, every file
/// whole. Returns its summary.
std::optional<Json> complete_case(const fs::path& dir, const MatrixCase& c, const std::string& in_hash,
                                  double& seconds) {
  if (!is_hevsim_output(dir.string())) return std::nullopt;
  try {
    const Json cj = read_json_file((dir / "case.json").string(), "case files");
    const Json* id = cj.find("id");
    const Json* base = cj.find("base");
    const Json* ov = cj.find("overrides");
    const Json* ih = cj.find("input_hash");
    const Json* files = cj.find("files");
    if (!id || !base || !ov || !ih || !files || id->string() != c.id || base->string() != c.base ||
        ov->dump(0) != overrides_json(c).dump(0) || ih->string() != in_hash)
      return std::nullopt;
    for (const char* name : kCaseFiles) {
      const Json* f = files->find(name);
      const Json* b = f ? f->find("bytes") : nullptr;
      const Json* h = f ? f->find("fnv1a64") : nullptr;
      std::string hash;
      std::uintmax_t bytes = 0;
      if (!b || !h || !hash_file(dir / name, hash, bytes) || static_cast<double>(bytes) != b->number() ||
          hash != h->string())
        return std::nullopt;
    }
    if (const Json* s = cj.find("seconds")) seconds = s->number();
    return read_json_file((dir / "summary.json").string(), "summary files");
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace hevsim::matrix
