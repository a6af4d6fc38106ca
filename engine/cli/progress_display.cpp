#include "engine/cli/progress_display.h"

#include <filmcomp/error.h>

#include <algorithm>
#include <cmath>

namespace filmcomp::cli {

namespace {

// The bar appears once a shot has taken this long (quick renders stay quiet), then is redrawn
// at this pace whether or not the fraction moved, so the times it shows stay live.
constexpr std::chrono::milliseconds kBarDelay{500};
constexpr std::chrono::milliseconds kBarPeriod{250};
constexpr int kBarCells = 20;  // the whole line then fits 80 columns

double secondsSince(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string ofTotal(size_t index, size_t count) {
    return "(" + std::to_string(index) + "/" + std::to_string(count) + ")";
}

}  // namespace

ProgressMode parseProgressMode(const std::string& text) {
    if (text == "bar") return ProgressMode::Bar;
    if (text == "lines") return ProgressMode::Lines;
    if (text == "none") return ProgressMode::None;
    throw Error("--progress expects bar, lines or none, not '" + text + "'");
}

ProgressMode defaultProgressMode(bool quiet, bool stderrIsTerminal) {
    if (quiet) return ProgressMode::None;
    return stderrIsTerminal ? ProgressMode::Bar : ProgressMode::Lines;
}

std::string durationText(double seconds) {
    char text[32];
    if (seconds < 59.95) {  // what "%.1f" would round to 60.0
        std::snprintf(text, sizeof text, "%.1f s", seconds);
    } else if (seconds < 3600) {
        const long whole = std::lround(seconds);
        std::snprintf(text, sizeof text, "%ld min %ld s", whole / 60, whole % 60);
    } else {
        const int minutes = int(seconds / 60);
        std::snprintf(text, sizeof text, "%d h %d min", minutes / 60, minutes % 60);
    }
    return text;
}

std::optional<double> secondsLeft(double fraction, double elapsedSeconds) {
    // Before this much is done the pace is mostly the render's start (reading headers, planning,
    // a depth scan), which says little about the rest.
    if (fraction < 0.02 || elapsedSeconds < 1.0) return std::nullopt;
    return elapsedSeconds * std::max(0.0, 1.0 - fraction) / fraction;
}

std::string timeLeftText(double seconds) {
    char text[40];
    if (seconds < 59.5) std::snprintf(text, sizeof text, "about %ld s left", std::max(1L, std::lround(seconds)));
    else if (seconds < 59.5 * 60) std::snprintf(text, sizeof text, "about %ld min left", std::lround(seconds / 60));
    else std::snprintf(text, sizeof text, "about %.1f h left", seconds / 3600);
    return text;
}

std::string barLine(double fraction, double elapsedSeconds, std::optional<double> left, const std::string& frame) {
    const double f = std::clamp(fraction, 0.0, 1.0);
    const int cells = int(f * kBarCells);
    // Rounded down, so 100% means done; the epsilon keeps 0.29 from showing 28%.
    const int percent = int(std::floor(f * 100 + 1e-9));
    char head[16];
    std::snprintf(head, sizeof head, "] %3d%%  ", percent);
    std::string line = "[" + std::string(size_t(cells), '#') + std::string(size_t(kBarCells - cells), ' ') + head +
                       durationText(elapsedSeconds) + ", " + (left ? timeLeftText(*left) : "estimating");
    if (!frame.empty()) line += "  " + frame;
    return line;
}

ShotProgress::ShotProgress(ProgressMode mode, size_t frameCount, std::FILE* out)
    : mode_(mode), frameCount_(std::max<size_t>(frameCount, 1)), out_(out) {
    if (mode_ == ProgressMode::Bar) ticker_ = std::thread([this] { tick(); });
}

ShotProgress::~ShotProgress() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stopping_ = true;
    }
    wake_.notify_all();
    if (ticker_.joinable()) ticker_.join();
    std::lock_guard<std::mutex> lock(mutex_);
    eraseBar();
}

void ShotProgress::tick() {
    std::unique_lock<std::mutex> lock(mutex_);
    if (wake_.wait_until(lock, start_ + kBarDelay, [this] { return stopping_; })) return;
    while (!stopping_) {
        drawBar();
        wake_.wait_for(lock, kBarPeriod, [this] { return stopping_; });
    }
}

void ShotProgress::startFrame(std::optional<int> frame) {
    std::lock_guard<std::mutex> lock(mutex_);
    frame_ = frame;
    frameStart_ = Clock::now();
    if (!firstRendered_) firstRendered_ = frameStart_;
    frameFraction_ = 0;
}

void ShotProgress::update(double fraction) { frameFraction_.store(std::clamp(fraction, 0.0, 1.0)); }

void ShotProgress::finishFrame(std::optional<int> frame) {
    // frameStart_ is only written by startFrame(), on this thread: read without the lock.
    frameEnded(frame, "done in " + durationText(secondsSince(frameStart_)));
}

void ShotProgress::skipFrame(std::optional<int> frame, const std::string& why) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        ++framesSkipped_;
    }
    frameEnded(frame, "skipped: " + why);
}

void ShotProgress::message(const std::string& line) {
    std::lock_guard<std::mutex> lock(mutex_);
    print(line, out_);  // the ticker draws the bar again below it
}

void ShotProgress::output(const std::string& line) {
    std::lock_guard<std::mutex> lock(mutex_);
    print(line, stdout);
}

void ShotProgress::frameEnded(std::optional<int> frame, const std::string& what) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++framesDone_;
    frame_.reset();
    frameFraction_ = 0;
    // A still (no frame) is one render: "done in 1.8 s".
    if (mode_ == ProgressMode::Lines)
        print(frame ? "frame " + std::to_string(*frame) + " " + what + " " + ofTotal(framesDone_, frameCount_) : what,
              out_);
    else if (barWidth_ > 0)
        drawBar();
}

void ShotProgress::drawBar() {
    const double shot = (double(framesDone_) + frameFraction_.load()) / double(frameCount_);
    shotFraction_ = std::max(shotFraction_, std::min(shot, 1.0));
    std::string frame;
    if (frameCount_ > 1 && frame_)
        frame = "frame " + std::to_string(*frame_) + " " + ofTotal(std::min(framesDone_ + 1, frameCount_), frameCount_);
    // Skipped frames took no time: the estimate is of the frames that render, from their pace.
    const size_t toRender = frameCount_ - std::min(framesSkipped_, frameCount_ - 1);
    const double rendered = (double(framesDone_ - framesSkipped_) + frameFraction_.load()) / double(toRender);
    const std::optional<double> left =
        firstRendered_ ? secondsLeft(std::min(rendered, 1.0), secondsSince(*firstRendered_)) : std::nullopt;
    std::string line = barLine(shotFraction_, secondsSince(start_), left, frame);
    const size_t width = line.size();
    if (width < barWidth_) line.append(barWidth_ - width, ' ');  // over the rest of a longer line
    std::fprintf(out_, "\r%s", line.c_str());
    std::fflush(out_);
    barWidth_ = width;
}

void ShotProgress::eraseBar() {
    if (barWidth_ == 0) return;
    std::fprintf(out_, "\r%s\r", std::string(barWidth_, ' ').c_str());
    std::fflush(out_);
    barWidth_ = 0;
}

void ShotProgress::print(const std::string& line, std::FILE* to) {
    eraseBar();
    std::fprintf(to, "%s\n", line.c_str());
    std::fflush(to);
}

}  // namespace filmcomp::cli
