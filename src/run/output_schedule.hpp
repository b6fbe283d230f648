#pragma once
// Internal to the run module: when the series rows, snapshots and pictures of [output] fall, in steps,
// and which were written last (so a restart neither repeats nor skips one).
#include <algorithm>
#include <cstdint>

#include "silodem/io/checkpoint.hpp"
#include "silodem/scene/scene.hpp"
#include "steps.hpp"

namespace silodem::run {

class OutputSchedule {
 public:
  OutputSchedule(const scene::Output& output, double dt)
      : seriesInterval_(stepsFor(output.seriesEvery, dt)),
        snapshotInterval_(stepsFor(output.snapshotEvery, dt)),
        renderInterval_(stepsFor(output.renderEvery, dt)),
        contacts_(output.contacts),
        contactsInterval_(stepsFor(output.contactsEvery, dt)) {}

  struct Due {
    bool series = false, snapshot = false, picture = false;
    bool contacts = false;  // the snapshot stores the contacts
    bool any() const { return series || snapshot || picture; }
  };
  // Series rows and snapshots at the start, at their intervals and at the end; pictures at theirs.
  Due due(std::int64_t step, bool atEnd) const {
    Due d;
    d.series =
        lastSeries_ != step && (lastSeries_ < 0 || atEnd || (seriesInterval_ > 0 && step % seriesInterval_ == 0));
    d.snapshot = lastSnapshot_ != step &&
                 (lastSnapshot_ < 0 || atEnd || (snapshotInterval_ > 0 && step % snapshotInterval_ == 0));
    d.picture = renderInterval_ > 0 && lastRender_ != step && step % renderInterval_ == 0;
    d.contacts = d.snapshot && contacts_ &&
                 (contactsInterval_ == 0 || lastSnapshot_ < 0 || atEnd || step % contactsInterval_ == 0);
    return d;
  }
  void written(const Due& d, std::int64_t step) {
    if (d.series) lastSeries_ = step;
    if (d.snapshot) lastSnapshot_ = step;
    if (d.picture) lastRender_ = step;
  }
  // The last step of a chunk that starts at `step`: no later than `limit`, nor than the next sample.
  std::int64_t chunkEnd(std::int64_t step, std::int64_t limit) const {
    for (std::int64_t interval : {seriesInterval_, snapshotInterval_, renderInterval_})
      if (interval > 0) limit = std::min(limit, step + interval - step % interval);
    return limit;
  }
  std::int64_t seriesInterval() const { return seriesInterval_; }
  std::int64_t renderInterval() const { return renderInterval_; }

  void save(io::CheckpointWriter& out) const {
    out.attribute("last_series_step", lastSeries_);
    out.attribute("last_snapshot_step", lastSnapshot_);
  }
  void restore(const io::CheckpointReader& in) {
    lastSeries_ = in.integerAttribute("last_series_step");
    lastSnapshot_ = in.integerAttribute("last_snapshot_step");
  }

 private:
  std::int64_t seriesInterval_, snapshotInterval_, renderInterval_;  // steps; 0: start and end only (no pictures)
  bool contacts_;
  std::int64_t contactsInterval_;  // steps between snapshots with contacts; 0: every snapshot
  std::int64_t lastSeries_ = -1, lastSnapshot_ = -1, lastRender_ = -1;
};

}  // namespace silodem::run
