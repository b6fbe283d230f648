#include "silodem/parallel/halo.hpp"

#include "silodem/parallel/mpi_communicator.hpp"

#include <algorithm>
#include <cstddef>
#include <limits>
#include <unordered_map>

namespace silodem::parallel {

namespace {

constexpr int tagCount = 11, tagRecords = 12, tagState = 13;

// Exchanges variable-length arrays of T with the given ranks (symmetric neighbour lists).
template <class T>
std::vector<std::vector<T>> exchange(MPI_Comm comm, const std::vector<int>& ranks,
                                     const std::vector<std::vector<T>>& outgoing) {
  const std::size_t n = ranks.size();
  std::vector<std::uint64_t> sendCounts(n), recvCounts(n);
  std::vector<MPI_Request> requests;
  requests.reserve(2 * n);
  for (std::size_t k = 0; k < n; ++k) {
    sendCounts[k] = outgoing[k].size();
    requests.emplace_back();
    MPI_Irecv(&recvCounts[k], 1, MPI_UINT64_T, ranks[k], tagCount, comm, &requests.back());
    requests.emplace_back();
    MPI_Isend(&sendCounts[k], 1, MPI_UINT64_T, ranks[k], tagCount, comm, &requests.back());
  }
  MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
  requests.clear();
  std::vector<std::vector<T>> incoming(n);
  for (std::size_t k = 0; k < n; ++k) {
    incoming[k].resize(recvCounts[k]);
    requests.emplace_back();
    MPI_Irecv(incoming[k].data(), static_cast<int>(recvCounts[k] * sizeof(T)), MPI_BYTE, ranks[k], tagRecords, comm,
              &requests.back());
    requests.emplace_back();
    MPI_Isend(outgoing[k].data(), static_cast<int>(outgoing[k].size() * sizeof(T)), MPI_BYTE, ranks[k], tagRecords,
              comm, &requests.back());
  }
  MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
  return incoming;
}

// Appends the particles packed in `bytes` (ParticleStore::pack) to the store.
void appendPacked(particles::ParticleStore& store, const std::vector<std::byte>& bytes, bool asOwned) {
  store.makeRoom(bytes.size() / std::max<std::size_t>(store.packedSize(), 1));
  for (std::size_t read = 0; read < bytes.size();) read += store.unpackAppend(bytes.data() + read, asOwned);
}

}  // namespace

struct Halo::Plan {
  std::vector<int> ranks;
  std::vector<std::vector<std::uint32_t>> send;  // owned slots, per neighbour
  std::vector<std::size_t> recvStart;            // first ghost slot from each neighbour; one past the end last
  std::vector<std::vector<std::byte>> sendBuffer, recvBuffer;
  std::vector<MPI_Request> requests;
  MPI_Comm comm = MPI_COMM_NULL;
  std::int64_t messagesSent = 0;
};

Halo::Halo() : plan_(std::make_unique<Plan>()) {}
Halo::~Halo() = default;

void Halo::build(particles::ParticleStore& store, const Decomposition& domains) {
  Plan& plan = *plan_;
  plan.ranks = domains.neighbours();
  const std::size_t n = plan.ranks.size();
  plan.send.assign(n, {});
  std::vector<std::vector<std::byte>> outgoing(n);
  for (std::uint32_t i = 0; i < store.owned; ++i)
    for (int r : domains.haloRanksOf(store.position[i])) {
      const std::size_t k =
          static_cast<std::size_t>(std::lower_bound(plan.ranks.begin(), plan.ranks.end(), r) - plan.ranks.begin());
      plan.send[k].push_back(i);
      store.pack(i, outgoing[k]);
    }
  plan.comm = communicator(domains.context());
  const auto incoming = exchange(plan.comm, plan.ranks, outgoing);
  plan.recvStart.assign(n + 1, store.size());
  for (std::size_t k = 0; k < n; ++k) {
    plan.recvStart[k] = store.size();
    appendPacked(store, incoming[k], false);
  }
  plan.recvStart[n] = store.size();
  const std::size_t bytes = store.stepPackedSize();  // only what the contact law reads travels
  plan.sendBuffer.resize(n);
  plan.recvBuffer.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    plan.sendBuffer[k].resize(plan.send[k].size() * bytes);
    plan.recvBuffer[k].resize((plan.recvStart[k + 1] - plan.recvStart[k]) * bytes);
  }
  plan.requests.resize(2 * n);
}

void Halo::start(const particles::ParticleStore& store) {
  Plan& plan = *plan_;
  const std::size_t n = plan.ranks.size();
  const std::size_t bytes = store.stepPackedSize();
  for (std::size_t k = 0; k < n; ++k)
    MPI_Irecv(plan.recvBuffer[k].data(), static_cast<int>(plan.recvBuffer[k].size()), MPI_BYTE, plan.ranks[k], tagState,
              plan.comm, &plan.requests[k]);
  for (std::size_t k = 0; k < n; ++k) {
    std::byte* out = plan.sendBuffer[k].data();
    for (std::uint32_t i : plan.send[k]) {
      store.packStep(i, out);
      out += bytes;
    }
    MPI_Isend(plan.sendBuffer[k].data(), static_cast<int>(plan.sendBuffer[k].size()), MPI_BYTE, plan.ranks[k], tagState,
              plan.comm, &plan.requests[n + k]);
  }
  plan.messagesSent += static_cast<std::int64_t>(n);
}

std::size_t Halo::neighbourCount() const { return plan_->ranks.size(); }
std::int64_t Halo::messagesSent() const { return plan_->messagesSent; }

void Halo::finish(particles::ParticleStore& store) {
  Plan& plan = *plan_;
  const std::size_t n = plan.ranks.size();
  const std::size_t bytes = store.stepPackedSize();
  MPI_Waitall(static_cast<int>(2 * n), plan.requests.data(), MPI_STATUSES_IGNORE);
  for (std::size_t k = 0; k < n; ++k) {
    const std::byte* in = plan.recvBuffer[k].data();
    for (std::size_t g = plan.recvStart[k]; g < plan.recvStart[k + 1]; ++g) {
      store.unpackStep(g, in);
      in += bytes;
    }
  }
}

std::int64_t migrate(particles::ParticleStore& store, contact::SavedSprings& springs, const Decomposition& domains) {
  const int ranks = domains.ranks(), me = domains.rank();
  if (ranks == 1) return 0;  // nowhere to go
  std::vector<std::vector<std::byte>> out(ranks);
  std::vector<std::vector<contact::SavedSprings::PairSpring>> pairOut(ranks);
  std::vector<std::vector<contact::SavedSprings::WallSpring>> wallOut(ranks);
  std::vector<std::vector<Vec3>> pairRollingOut(ranks), wallRollingOut(ranks);
  std::unordered_map<ParticleId, int> leaving;
  const auto keep = particles::slotsStaying(store.owned, [&](std::uint32_t i) {
    const int r = domains.rankOf(store.position[i]);
    if (r == me) return true;
    store.pack(i, out[r]);
    leaving.emplace(store.id[i], r);
    return false;
  });
  if (!leaving.empty()) {
    // The springs are many and the leavers few: a byte an id over the leavers' range says which may leave
    // before the map is asked (a table at most a byte a spring).
    ParticleId lowest = std::numeric_limits<ParticleId>::max(), highest = 0;
    for (const auto& [id, rank] : leaving) {
      lowest = std::min(lowest, id);
      highest = std::max(highest, id);
    }
    std::vector<std::uint8_t> mayLeave;
    if (highest - lowest < springs.pairs.size() + springs.walls.size()) {
      mayLeave.assign(highest - lowest + 1, 0);
      for (const auto& [id, rank] : leaving) mayLeave[id - lowest] = 1;
    }
    auto destination = [&](ParticleId id) {  // the rank a leaver goes to, else -1
      if (id < lowest || id > highest || (!mayLeave.empty() && !mayLeave[id - lowest])) return -1;
      const auto it = leaving.find(id);
      return it == leaving.end() ? -1 : it->second;
    };
    const bool rolling = !springs.pairRolling.empty() || !springs.wallRolling.empty();
    for (std::size_t k = 0; k < springs.pairs.size(); ++k)
      for (const ParticleId id : {springs.pairs[k].a, springs.pairs[k].b})
        if (const int r = destination(id); r >= 0) {
          pairOut[r].push_back(springs.pairs[k]);
          if (rolling) pairRollingOut[r].push_back(springs.pairRolling[k]);
        }
    for (std::size_t k = 0; k < springs.walls.size(); ++k)
      if (const int r = destination(springs.walls[k].particle); r >= 0) {
        wallOut[r].push_back(springs.walls[k]);
        if (rolling) wallRollingOut[r].push_back(springs.wallRolling[k]);
      }
  }
  // Any rank may receive after a repartition: every rank exchanges with every other here (at rebuilds
  // only, never per step).
  std::vector<int> all;
  for (int r = 0; r < ranks; ++r)
    if (r != me) all.push_back(r);
  auto pick = [&](auto& perRank) {
    std::remove_reference_t<decltype(perRank)> result;
    for (int r : all) result.push_back(std::move(perRank[r]));
    return result;
  };
  auto outRecords = pick(out);
  auto outPairs = pick(pairOut);
  auto outWalls = pick(wallOut);
  auto outPairRolling = pick(pairRollingOut);
  auto outWallRolling = pick(wallRollingOut);
  const MPI_Comm comm = communicator(domains.context());
  const auto inRecords = exchange(comm, all, outRecords);
  const auto inPairs = exchange(comm, all, outPairs);
  const auto inWalls = exchange(comm, all, outWalls);
  const auto inPairRolling = exchange(comm, all, outPairRolling);
  const auto inWallRolling = exchange(comm, all, outWallRolling);
  if (keep) store.permute(*keep);
  for (const auto& records : inRecords) appendPacked(store, records, true);
  const std::size_t sortedPairs = springs.pairs.size(), sortedWalls = springs.walls.size();  // saved in order
  bool added = false;
  auto append = [&](auto& springList, const auto& in) {
    for (const auto& list : in) {
      springList.insert(springList.end(), list.begin(), list.end());
      added |= !list.empty();
    }
  };
  append(springs.pairs, inPairs);
  append(springs.walls, inWalls);
  append(springs.pairRolling, inPairRolling);
  append(springs.wallRolling, inWallRolling);
  if (added) contact::sortSprings(springs, sortedPairs, sortedWalls);
  return static_cast<std::int64_t>(leaving.size());
}

}  // namespace silodem::parallel
