#pragma once
// Tiles by (node hash, tile index). An entry is pinned while requests of the current render still
// need it (its pending-use count, set by the demand pass), so nothing is computed twice in one
// render; once no one needs it, it stays only while all the tiles held fit the byte budget
// (least recently used go first), to serve later renders of the same graph. So the cache holds
// at most max(budget, what the render still needs).
#include <filmcomp/image.h>

#include <tbb/collaborative_call_once.h>

#include <atomic>
#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <unordered_map>

namespace filmcomp::engine {

struct TileKey {
    uint64_t nodeHash = 0;
    int tx = 0, ty = 0;
    friend bool operator==(const TileKey& a, const TileKey& b) {
        return a.nodeHash == b.nodeHash && a.tx == b.tx && a.ty == b.ty;
    }
};

struct TileKeyHash {
    size_t operator()(const TileKey& k) const {
        uint64_t h = k.nodeHash ^ (uint64_t(uint32_t(k.tx)) * 0x9E3779B97F4A7C15ull);
        h ^= uint64_t(uint32_t(k.ty)) * 0xC2B2AE3D27D4EB4Full;
        return size_t(h ^ (h >> 29));
    }
};

using TilePtr = std::shared_ptr<const ImageBuffer>;

struct CacheEntry {
    tbb::collaborative_once_flag once;
    TilePtr tile;                 // set inside `once`
    std::atomic<long> pendingUses{0};
    size_t chargedBytes = 0;      // its part of the held bytes: 0 for a forwarded tile (shared memory)
    std::list<TileKey>::iterator lruPosition;
    bool inLru = false;
};

class TileCache {
public:
    explicit TileCache(size_t budgetBytes) : budget_(budgetBytes) {}

    // The entry for `key`, created when absent. Shared so that eviction cannot pull it away from
    // a thread that is using it.
    std::shared_ptr<CacheEntry> entry(const TileKey& key);
    // Records that one pending use of a computed entry is done; unpinned entries join the LRU.
    void release(const TileKey& key, const std::shared_ptr<CacheEntry>& entry);
    // After a render (finished or failed): unpin everything, drop entries never computed.
    struct Accounts {
        size_t heldBytes = 0;     // tile memory kept for later renders
        long long unreleased = 0;  // demanded uses nobody released: 0 unless the render failed
    };
    Accounts endRender();
    // `entry` now holds a newly computed tile of `bytes` (forwarded tiles share memory: 0).
    void added(CacheEntry& entry, size_t bytes);


private:
    void evictOverBudget();  // caller holds mutex_

    std::mutex mutex_;
    size_t budget_;
    size_t heldBytes_ = 0;  // every computed tile in the map
    std::unordered_map<TileKey, std::shared_ptr<CacheEntry>, TileKeyHash> entries_;
    std::list<TileKey> lru_;  // front = least recently released
};

}  // namespace filmcomp::engine
