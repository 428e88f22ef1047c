//! The counting allocator the `sylva` binary installs: peaks of a phase, not of the process.

use sylva::model::heap::{CountingAlloc, peak_since_reset_bytes, reset_peak};

#[global_allocator]
static ALLOCATOR: CountingAlloc = CountingAlloc;

#[test]
fn the_peak_of_a_phase_counts_what_it_allocated_and_not_what_came_before() {
    let before: Vec<u8> = vec![1; 8 << 20];
    reset_peak();
    {
        let mut v: Vec<u8> = Vec::with_capacity(1 << 20);
        v.resize(4 << 20, 7); // grown by realloc
        std::hint::black_box(&v);
    }
    let peak = peak_since_reset_bytes().expect("installed");
    // Other test threads may allocate a little at the same time.
    assert!((4 << 20..7 << 20).contains(&peak), "{peak}");
    reset_peak();
    assert!(peak_since_reset_bytes().unwrap() < 1 << 20);
    drop(before);
}
