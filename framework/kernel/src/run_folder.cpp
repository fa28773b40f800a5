// The run folder writer (kernel/run_folder.hpp).
#include "kernel/run_folder.hpp"

#include <stdexcept>

namespace hevsim::kernel {

RunFolder::RunFolder(const std::string& dir, bool force) : dir_(std::make_unique<AtomicDir>(dir, force)) {}
RunFolder::RunFolder() = default;
RunFolder::~RunFolder() = default;

CsvWriter& RunFolder::timeseries(std::size_t step, bool background) {
  if (ts_) throw std::logic_error("RunFolder::timeseries() called twice");
  ts_ = std::make_unique<CsvWriter>(dir_ ? CsvWriter::to_file(dir_->temp_path() + "/timeseries.csv", step)
                                         : CsvWriter::to_string(ts_text_, step));
  ts_->hash_bytes(hash_);
  ts_->background(background && dir_ != nullptr);
  return *ts_;
}

CsvWriter& RunFolder::timeseries_file(const std::string& name, std::size_t step, bool background) {
  if (name == "timeseries.csv" || extra_.count(name) || kept_.count(name))
    throw std::logic_error("RunFolder::timeseries_file(): '" + name + "' twice");
  Extra& e = extra_[name];
  e.writer = std::make_unique<CsvWriter>(dir_ ? CsvWriter::to_file(dir_->temp_path() + "/" + name, step)
                                              : CsvWriter::to_string(e.text, step));
  e.writer->hash_bytes(hash_);
  e.writer->background(background && dir_ != nullptr);
  return *e.writer;
}

void RunFolder::put(const std::string& name, const std::string& content) {
  if (hash_) facts_[name] = {content.size(), fnv1a64(content.data(), content.size())};
  if (dir_)
    dir_->write(name, content);
  else
    kept_[name] = content;
}

void RunFolder::write(const std::string& name, const std::string& content) { put(name, content); }

const std::map<std::string, RunFolder::FileFacts>& RunFolder::files() {
  if (ts_ && hash_) facts_["timeseries.csv"] = {ts_->bytes(), ts_->fnv1a64()};
  for (const auto& e : extra_)
    if (hash_) facts_[e.first] = {e.second.writer->bytes(), e.second.writer->fnv1a64()};
  return facts_;
}

void RunFolder::place(const std::string& dir, bool force) {
  if (dir_) throw std::logic_error("RunFolder::place() on a folder that has its place");
  dir_ = std::make_unique<AtomicDir>(dir, force);
  if (ts_) dir_->write("timeseries.csv", ts_text_);
  for (auto& e : extra_) {
    dir_->write(e.first, e.second.text);
    e.second.text.clear();
  }
  for (const auto& f : kept_) dir_->write(f.first, f.second);
  kept_.clear();
  ts_text_.clear();
}

void RunFolder::commit() {
  if (!dir_) throw std::logic_error("RunFolder::commit() before place()");
  dir_->commit();
}

}  // namespace hevsim::kernel
