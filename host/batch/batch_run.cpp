#include "host/batch/batch_run.hpp"

#include "host/batch/completion.hpp"
#include "host/datasets/scaling.hpp"
#include "host/io/image_file.hpp"
#include "host/io/json_writer.hpp"
#include "host/model/model.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <thread>

namespace matchboost::batch {

namespace {

namespace fs = std::filesystem;

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// Every file name any mode writes: all are cleared before a pair is redone, so a rerun
// with other settings (another mode, --no-volume) leaves no stale file behind.
std::vector<std::string> every_output_name() {
  std::vector<std::string> names;
  for (const Task task : {Task::stereo, Task::flow, Task::change})
    for (const bool refined : {false, true}) {
      Regularisation everything;
      everything.crf = CrfParams{};
      everything.left_right_check = true;
      everything.sgm = FusedSgmParams{};
      if (refined) {
        everything.refine = FlowRefinementParams{};
        everything.dis_fusion = FlowProposalFusion{};
      }
      for (const std::string& name : pair_output_files(task, OutputFiles{io::NpyDtype::float32, true}, everything))
        if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
    }
  return names;
}

// A pair on its way through the stages.
struct Job {
  const ManifestPair* pair = nullptr;
  std::string settings;
  PairReport report;
  std::optional<PreparedPair> prepared;  // empty once skipped or failed
  cv::Mat first, second;                 // the images (the CRF's colour features)
  FramesAsRead as_read;                  // before --scale, where flow's refinement needs them
};

// A fixed-capacity hand-over from a worker's preparation thread to the worker.
class JobQueue {
 public:
  explicit JobQueue(std::size_t capacity) : capacity_(capacity) {}
  // Blocks while full; false once closed (the job is dropped).
  bool push(Job job) {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return closed_ || jobs_.size() < capacity_; });
    if (closed_) return false;
    jobs_.push_back(std::move(job));
    changed_.notify_all();
    return true;
  }
  // Blocks while empty; nullopt once closed and drained.
  std::optional<Job> pop() {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return closed_ || !jobs_.empty(); });
    if (jobs_.empty()) return std::nullopt;
    Job job = std::move(jobs_.front());
    jobs_.pop_front();
    changed_.notify_all();
    return job;
  }
  void close() {
    const std::lock_guard lock(mutex_);
    closed_ = true;
    changed_.notify_all();
  }

 private:
  std::size_t capacity_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Job> jobs_;
  bool closed_ = false;
};

class BatchRun {
 public:
  BatchRun(const BatchOptions& options, std::vector<const ManifestPair*> pairs, BatchReporter& reporter,
           std::string model_hash)
      : options_(options), pairs_(std::move(pairs)), reporter_(reporter), model_hash_(std::move(model_hash)),
        output_names_(pair_output_files(options.spec.task, options.output, options.regularisation)) {}

  // Runs one worker on `matcher` until the pairs run out or the batch stops.
  void work(int worker, const Matcher& matcher) {
    if (options_.prefetch == 0) {
      guarded([&] {
        while (std::optional<Job> job = prepare_next(worker, matcher)) finish(*job, matcher);
      });
      return;
    }
    JobQueue queue(static_cast<std::size_t>(options_.prefetch));
    const int threads = std::max(1, options_.prepare_threads);
    std::atomic<int> preparing{threads};
    std::vector<std::thread> preparation;
    for (int t = 0; t < threads; ++t)
      preparation.emplace_back([&] {
        guarded([&] {
          while (std::optional<Job> job = prepare_next(worker, matcher))
            if (!queue.push(std::move(*job))) break;
        });
        if (--preparing == 0) queue.close();
      });
    guarded([&] {
      while (std::optional<Job> job = queue.pop()) {
        if (stop_) break;
        finish(*job, matcher);
      }
    });
    queue.close();
    for (std::thread& t : preparation) t.join();
  }

  // The first error that stopped the batch, rethrown.
  void rethrow_failure() {
    if (failure_) std::rethrow_exception(failure_);
  }

 private:
  template <typename Body>
  void guarded(Body&& body) {
    try {
      body();
    } catch (...) {
      const std::lock_guard lock(failure_mutex_);
      if (!failure_) failure_ = std::current_exception();
      stop_ = true;
    }
  }

  std::string folder_of(const ManifestPair& pair) const { return (fs::path(options_.out_dir) / pair.name).string(); }

  // The next pair of the shard through the completion check, decoding and the stacks;
  // nullopt when none is left or the batch stops.
  std::optional<Job> prepare_next(int worker, const Matcher& matcher) {
    if (stop_) return std::nullopt;
    const std::size_t slot = next_.fetch_add(1);
    if (slot >= pairs_.size()) return std::nullopt;
    Job job;
    job.pair = pairs_[slot];
    job.settings = pair_settings_json(options_, *job.pair, model_hash_);
    PairReport& r = job.report;
    r.line = job.pair->line;
    r.name = job.pair->name;
    r.worker = worker;
    r.device = matcher.context() ? matcher.context()->info().name : compute_path_name(matcher.path());

    auto start = std::chrono::steady_clock::now();
    const std::string not_done = why_not_done(folder_of(*job.pair), job.pair->name, job.settings, output_names_);
    r.check_ms = ms_since(start);
    if (not_done.empty()) {
      r.result = PairResult::skipped;
      r.reason = "already done";
      return job;
    }
    try {
      start = std::chrono::steady_clock::now();
      cv::Mat first = io::read_colour(job.pair->first_path), second = io::read_colour(job.pair->second_path);
      if (first.size() != second.size())
        throw std::runtime_error("the images differ in size: " + job.pair->first_path + " is " +
                                 std::to_string(first.cols) + "x" + std::to_string(first.rows) + ", " +
                                 job.pair->second_path + " is " + std::to_string(second.cols) + "x" +
                                 std::to_string(second.rows));
      MatchFrames frames = frames_for_matching(first, second, options_.scale);
      first = frames.first;
      second = frames.second;
      if (options_.regularisation.refine) job.as_read = std::move(frames.as_read);
      r.read_ms = ms_since(start);
      r.width = first.cols;
      r.height = first.rows;
      check_candidates_fit(options_.spec.candidates, first.cols, first.rows);
      job.prepared = matcher.prepare(first, second);
      job.first = first;
      job.second = second;
      r.features_ms = job.prepared->features_ms;
    } catch (const std::exception& e) {
      r.result = PairResult::failed;
      r.reason = e.what();
    }
    return job;
  }

  // Evaluates a prepared job and writes its outputs, then reports it.
  void finish(Job& job, const Matcher& matcher) {
    PairReport& r = job.report;
    if (job.prepared) {
      std::vector<float> cost;
      try {
        const auto start = std::chrono::steady_clock::now();
        cost = matcher.cost_volume(*job.prepared, options_.spec.candidates);
        r.volume_ms = ms_since(start);
        check_validation(matcher);
      } catch (const std::exception& e) {
        r.result = PairResult::failed;
        r.reason = e.what();
      }
      job.prepared.reset();  // the stacks are large; free them before writing
      if (r.result == PairResult::done) {
        // Timed with the writing, as the decisions and the CRF always were.
        const auto start = std::chrono::steady_clock::now();
        const matchboost::MatchResult result = derive_match_result(options_.spec, std::move(cost), job.first, job.second,
                                                                   options_.regularisation, matcher.context(), job.as_read);
        write(job, result, matcher);  // errors here stop the batch
        r.write_ms = ms_since(start);
      }
    }
    reporter_.pair(r);
    if (options_.on_pair_reported) options_.on_pair_reported(r);
  }

  void write(const Job& job, const matchboost::MatchResult& result, const Matcher& matcher) {
    const std::string folder = folder_of(*job.pair);
    std::error_code error;
    fs::create_directories(folder, error);
    if (error || !fs::is_directory(folder))
      throw std::runtime_error(folder + ": cannot create the pair's output folder: " + error.message());
    clear_pair_folder(folder, every_output_name());
    write_pair_outputs(folder, result, options_.output,
                       {job.pair->first_path, job.pair->second_path, options_.model_path, model_hash_, matcher.path(),
                        options_.path_reason, options_.scale});
    write_completion_record(folder, job.pair->name, job.settings, output_names_);
  }

  void check_validation(const Matcher& matcher) const {
    if (!options_.validation) return;
    if (const auto messages = matcher.take_validation_messages(); !messages.empty())
      throw std::runtime_error(std::to_string(messages.size()) + " Vulkan validation message(s); first: " +
                               messages.front());
  }

  const BatchOptions& options_;
  std::vector<const ManifestPair*> pairs_;
  BatchReporter& reporter_;
  std::string model_hash_;
  std::vector<std::string> output_names_;
  std::atomic<std::size_t> next_{0};
  std::atomic<bool> stop_{false};
  std::mutex failure_mutex_;
  std::exception_ptr failure_;
};

void create_folder(const std::string& folder, const char* what) {
  std::error_code error;
  fs::create_directories(folder, error);
  if (error || !fs::is_directory(folder))
    throw std::runtime_error(folder + ": cannot create the " + what + ": " +
                             (error ? error.message() : std::string("not a folder")));
}

}  // namespace

namespace {

// Every parameter of the CRF, so that changing any one redoes the pair. The left-right
// check is recorded only when on, so the settings of earlier runs stay what they were.
std::string crf_settings_json(const Regularisation& regularisation) {
  const std::optional<CrfParams>& crf = regularisation.crf;
  if (!crf) return "false";
  JsonObject json;
  json.add_exact("sigma_app", crf->sigma_app)
      .add_exact("sigma_loc", crf->sigma_loc)
      .add_exact("sigma_pln", crf->sigma_pln)
      .add_exact("weight", crf->weight)
      .add("iterations", crf->iterations)
      .add_exact("convergence", crf->convergence)
      .add("planarity", crf->planarity)
      .add("ransac_samples", crf->ransac_samples)
      .add("ransac_hypotheses", crf->ransac_hypotheses)
      .add("seed", static_cast<long long>(crf->seed));
  if (regularisation.left_right_check) json.add("left_right_check", true);
  return json.str();
}

// The fused SGM's parameters, only when on, so that the settings of runs without it
// stay what they were.
void add_sgm_settings(JsonObject& json, const Regularisation& regularisation) {
  const std::optional<FusedSgmParams>& sgm = regularisation.sgm;
  if (!sgm) return;
  json.add_raw("sgm", JsonObject()
                          .add("p1", sgm->penalties.p1)
                          .add("p2", sgm->penalties.p2)
                          .add_exact("learned_share", sgm->learned_share)
                          .add("census_width", sgm->census.width)
                          .add("census_height", sgm->census.height)
                          .str());
}

// Flow's refinement, only when on, likewise.
void add_refinement_settings(JsonObject& json, const Regularisation& regularisation) {
  const std::optional<FlowRefinementParams>& refine = regularisation.refine;
  if (!refine) return;
  json.add_raw("refine", JsonObject()
                             .add_exact("alpha", refine->alpha)
                             .add_exact("delta", refine->delta)
                             .add_exact("gamma", refine->gamma)
                             .add("fixed_point_iterations", refine->fixed_point_iterations)
                             .add("sor_iterations", refine->sor_iterations)
                             .add_exact("omega", refine->omega)
                             .str());
}

// Only when on: settings of runs from before census fusion keep their text (and are not redone).
void add_census_fusion_settings(JsonObject& json, const Regularisation& regularisation) {
  const std::optional<FlowCensusFusion>& fusion = regularisation.census_fusion;
  if (!fusion) return;
  json.add_raw("census_fusion", JsonObject()
                                    .add_exact("learned_share", fusion->learned_share)
                                    .add("census_width", fusion->census.width)
                                    .add("census_height", fusion->census.height)
                                    .str());
}

// Only when on, as census fusion.
void add_flow_sgm_settings(JsonObject& json, const Regularisation& regularisation) {
  const std::optional<FlowSgmParams>& sgm = regularisation.flow_sgm;
  if (!sgm) return;
  json.add_raw("flow_sgm", JsonObject().add("p1", sgm->penalties.p1).add("p2", sgm->penalties.p2).str());
}

// Only when on, as census fusion.
void add_dis_fusion_settings(JsonObject& json, const Regularisation& regularisation) {
  const std::optional<FlowProposalFusion>& fusion = regularisation.dis_fusion;
  if (!fusion) return;
  json.add_raw("dis_fusion", JsonObject()
                                 .add("window_radius", fusion->window_radius)
                                 .add_exact("gradient_weight", fusion->gradient_weight)
                                 .add("median", fusion->median)
                                 .add_exact("alpha", fusion->refinement.alpha)
                                 .add("fixed_point_iterations", fusion->refinement.fixed_point_iterations)
                                 .str());
}

}  // namespace

std::string pair_settings_json(const BatchOptions& options, const ManifestPair& pair, const std::string& model_hash) {
  JsonObject json;
  json.add("mode", datasets::task_name(options.spec.task))
      .add("first", pair.first_path)
      .add("second", pair.second_path)
      .add("model", options.model_path)
      .add("model_hash", model_hash)
      .add_raw("range", "{" + options.spec.candidate_json + "}")
      .add("dtype", dtype_name(options.output.dtype))
      .add("volume", options.output.write_volume)
      .add("path", compute_path_name(options.path))
      .add_exact("scale", options.scale)
      .add_raw("crf", crf_settings_json(options.regularisation));
  add_sgm_settings(json, options.regularisation);
  add_refinement_settings(json, options.regularisation);
  add_census_fusion_settings(json, options.regularisation);
  add_flow_sgm_settings(json, options.regularisation);
  add_dis_fusion_settings(json, options.regularisation);
  return json.str();
}

BatchTotals run_batch(const BatchOptions& options) {
  if (options.devices.empty()) throw std::invalid_argument("batch: no devices");
  if (options.prefetch < 0) throw std::invalid_argument("batch: prefetch must be >= 0");
  check_regularisation(options.spec.task, options.regularisation);  // before any pair is started
  datasets::scaled_size(cv::Size(1, 1), options.scale);  // std::invalid_argument unless finite and positive
  for (const ManifestPair& pair : options.pairs)
    if (pair.name == kLogFolderName)
      throw std::runtime_error("manifest line " + std::to_string(pair.line) + ": the name '" + pair.name +
                               "' is reserved for the batch logs");
  std::vector<const ManifestPair*> mine;
  for (std::size_t i = 0; i < options.pairs.size(); ++i)
    if (options.shard.takes(i)) mine.push_back(&options.pairs[i]);

  const model::Model model = model::load_model(options.model_path);
  const std::string model_hash = model::model_hash(model);
  // One matcher (model copy, device context) per worker, set up once for the batch.
  std::vector<std::unique_ptr<Matcher>> matchers;
  const std::size_t workers = options.path == ComputePath::vulkan ? options.devices.size() : 1;
  for (std::size_t w = 0; w < workers; ++w) {
    MatcherOptions m;
    m.path = options.path;
    m.device = options.devices[w];
    m.validation = options.validation;
    matchers.push_back(std::make_unique<Matcher>(model, m));
  }

  create_folder(options.out_dir, "output folder");
  const std::string log_path =
      !options.log_path.empty()
          ? options.log_path
          : (fs::path(options.out_dir) / kLogFolderName /
             ("shard-" + std::to_string(options.shard.index) + "-of-" + std::to_string(options.shard.count) + ".jsonl"))
                .string();
  create_folder(fs::path(log_path).parent_path().string(), "log folder");
  RunLog log(log_path);
  BatchReporter reporter(log, static_cast<int>(mine.size()), options.terminal, options.position_label);

  std::string devices = "[";
  for (const std::unique_ptr<Matcher>& m : matchers) {
    if (devices.size() > 1) devices += ',';
    devices += JsonObject::quote(m->context() ? m->context()->info().describe() : compute_path_name(m->path()));
  }
  devices += "]";
  reporter.start(JsonObject()
                     .add("event", "start")
                     .add("shard", options.shard.label())
                     .add("shard_source", options.shard.source)
                     .add("manifest_pairs", static_cast<long long>(options.pairs.size()))
                     .add("pairs", static_cast<long long>(mine.size()))
                     .add("mode", datasets::task_name(options.spec.task))
                     .add("scale", options.scale)
                     .add("crf", options.regularisation.crf.has_value())
                     .add("path", compute_path_name(options.path))
                     .add("path_reason", options.path_reason)
                     .add("model", options.model_path)
                     .add("model_hash", model_hash)
                     .add("out", options.out_dir)
                     .add_raw("devices", devices)
                     .add("prefetch", options.prefetch)
                     .add("prepare_threads", options.prepare_threads)
                     .add("pid", static_cast<long long>(::getpid()))
                     .str());

  BatchRun run(options, std::move(mine), reporter, model_hash);
  std::vector<std::thread> threads;
  for (std::size_t w = 1; w < matchers.size(); ++w)
    threads.emplace_back([&, w] { run.work(static_cast<int>(w), *matchers[w]); });
  run.work(0, *matchers[0]);
  for (std::thread& t : threads) t.join();
  run.rethrow_failure();
  return reporter.finish("", static_cast<int>(matchers.size()));
}

}  // namespace matchboost::batch
