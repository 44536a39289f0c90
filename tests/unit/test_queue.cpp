/* The lock-free queue between the daemon's threads (queue.h). */
#include <catch2/catch.hpp>

#include <cstdint>
#include <thread>

extern "C" {
#include "queue.h"
}

struct record {
    uint64_t sequence;
    uint64_t check;
};

TEST_CASE("a queue gives records back in the order they were pushed")
{
    tp_queue *queue = tp_queue_new(8, sizeof(record));
    REQUIRE(queue);
    for (uint64_t i = 0; i < 5; i++) {
        record r = {i, ~i};
        REQUIRE(tp_queue_push(queue, &r) == 0);
    }
    CHECK(tp_queue_length(queue) == 5);
    for (uint64_t i = 0; i < 5; i++) {
        record r = {0, 0};
        REQUIRE(tp_queue_pop(queue, &r) == 1);
        CHECK(r.sequence == i);
        CHECK(r.check == ~i);
    }
    record r;
    CHECK(tp_queue_pop(queue, &r) == 0);
    tp_queue_free(queue);
}

TEST_CASE("a full queue refuses a record and takes it again once one is popped")
{
    tp_queue *queue = tp_queue_new(3, sizeof(record));
    REQUIRE(queue);
    CHECK(tp_queue_capacity(queue) == 4);
    record r = {0, 0};
    for (int i = 0; i < 4; i++)
        REQUIRE(tp_queue_push(queue, &r) == 0);
    CHECK(tp_queue_push(queue, &r) == -1);
    CHECK(tp_queue_length(queue) == 4);
    REQUIRE(tp_queue_pop(queue, &r) == 1);
    CHECK(tp_queue_push(queue, &r) == 0);
    tp_queue_free(queue);
}

TEST_CASE("a queue wraps around its slots many times without losing a record")
{
    tp_queue *queue = tp_queue_new(4, sizeof(record));
    REQUIRE(queue);
    uint64_t next_out = 0;
    for (uint64_t i = 0; i < 1000; i++) {
        record r = {i, ~i};
        REQUIRE(tp_queue_push(queue, &r) == 0);
        if (i % 3 == 2) {
            while (tp_queue_pop(queue, &r) == 1)
                CHECK(r.sequence == next_out++);
        }
    }
    record r;
    while (tp_queue_pop(queue, &r) == 1)
        CHECK(r.sequence == next_out++);
    CHECK(next_out == 1000);
    tp_queue_free(queue);
}

TEST_CASE("a queue refuses a zero or oversized capacity")
{
    CHECK(tp_queue_new(0, 8) == nullptr);
    CHECK(tp_queue_new(8, 0) == nullptr);
    CHECK(tp_queue_new((size_t)1 << 30, 8) == nullptr);
}

TEST_CASE("a producer and a consumer thread pass 200000 records intact and in order")
{
    tp_queue *queue = tp_queue_new(64, sizeof(record));
    REQUIRE(queue);
    constexpr uint64_t count = 200000;
    std::thread producer([queue] {
        for (uint64_t i = 0; i < count; i++) {
            record r = {i, i * 2654435761u};
            while (tp_queue_push(queue, &r) != 0)
                std::this_thread::yield();
        }
    });
    uint64_t received = 0, out_of_order = 0, corrupted = 0;
    while (received < count) {
        record r;
        if (tp_queue_pop(queue, &r) == 0) {
            std::this_thread::yield();
            continue;
        }
        out_of_order += r.sequence != received;
        corrupted += r.check != r.sequence * 2654435761u;
        received++;
    }
    producer.join();
    CHECK(out_of_order == 0);
    CHECK(corrupted == 0);
    CHECK(tp_queue_length(queue) == 0);
    tp_queue_free(queue);
}
