#pragma once
// How the CLI shows a shot's progress on stderr: a bar redrawn in place on a terminal, one line
// per frame for farm logs, or nothing. In the library (not engine/cli/) so that tests reach it;
// not part of the public API.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace filmcomp::cli {

enum class ProgressMode { Bar, Lines, None };

ProgressMode parseProgressMode(const std::string& text);  // "bar" | "lines" | "none"; throws Error
ProgressMode defaultProgressMode(bool quiet, bool stderrIsTerminal);  // quiet: None, a terminal: Bar, else Lines

// "1.8 s", "2 min 5 s", "1 h 12 min".
std::string durationText(double seconds);
// Time left if the rest goes as fast as what is done; none while too little is done to tell.
std::optional<double> secondsLeft(double fraction, double elapsedSeconds);
// "about 12 s left", "about 3 min left", "about 1.5 h left".
std::string timeLeftText(double seconds);
// The bar's line, without the carriage return: "[####    ]  42%  1.8 s, about 2 s left" and then
// `frame` ("frame 1004 (12/100)") when not empty; "estimating" without `secondsLeft`.
std::string barLine(double fraction, double elapsedSeconds, std::optional<double> secondsLeft,
                    const std::string& frame);

// A shot's progress, frame after frame. update() may come from any thread; the rest from the
// thread rendering the frames.
class ShotProgress {
public:
    ShotProgress(ProgressMode mode, size_t frameCount, std::FILE* out = stderr);
    ~ShotProgress();  // erases a bar still shown; stops the ticker
    ShotProgress(const ShotProgress&) = delete;
    ShotProgress& operator=(const ShotProgress&) = delete;

    void startFrame(std::optional<int> frame);     // the next frame of frameCount begins
    void update(double fraction);   // the engine's progress callback for the current frame
    void finishFrame(std::optional<int> frame);    // Lines: "frame 1004 done in 1.8 s (12/100)"; Bar: advances
    void skipFrame(std::optional<int> frame, const std::string& why);  // Lines: "frame 1004 skipped: output exists (13/100)"
    void message(const std::string& line);  // a line of its own, in every mode, without garbling a bar
    void output(const std::string& line);   // the same on stdout (e.g. "wrote ..."), the bar erased first

private:
    using Clock = std::chrono::steady_clock;
    void tick();
    void frameEnded(std::optional<int> frame, const std::string& what);
    void drawBar();   // with mutex_ held
    void eraseBar();  // with mutex_ held
    void print(const std::string& line, std::FILE* to);  // with mutex_ held

    const ProgressMode mode_;
    const size_t frameCount_;
    std::FILE* const out_;
    const Clock::time_point start_ = Clock::now();

    std::mutex mutex_;
    std::condition_variable wake_;
    bool stopping_ = false;
    size_t framesDone_ = 0;
    size_t framesSkipped_ = 0;  // of those, skipped: the time left is estimated from the others
    std::optional<Clock::time_point> firstRendered_;  // when the first frame not skipped began
    std::optional<int> frame_;  // the one being rendered (none for a still)
    Clock::time_point frameStart_ = start_;
    // Stored by update() without the lock: a terminal slow to take the bar never holds up a tile.
    std::atomic<double> frameFraction_{0};
    double shotFraction_ = 0;  // the largest shown, so the bar never goes back
    size_t barWidth_ = 0;      // of the line on screen; 0 when none is
    std::thread ticker_;       // Bar mode only
};

}  // namespace filmcomp::cli
