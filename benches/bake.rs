//! Bake benchmark: groom in, median/min/max wall time of placing and growing guides out (run with `cargo bench --bench bake`).

mod common;
use common::time;

use comb::groom::{self, load};

fn main() {
    let runs = 11;
    println!("comb bake benchmark, {runs} runs after one warm-up; milliseconds (median, min, max)");
    let embedded = load::load_default(&[]).unwrap();
    let mesh = groom::load_mesh(&embedded).unwrap();
    let map = groom::load_hair_map(&embedded).unwrap();
    for count in [400u32, 10_000, 100_000] {
        let loaded = load::load_default(&[format!("guides.count={count}")]).unwrap();
        let (med, lo, hi) = time(runs, || {
            groom::bake_guides(&loaded.groom, &mesh, map.as_ref(), "bench").unwrap()
        });
        println!("place + grow {count:>7} guides (sphere + hair map):  {med:8.2}  ({lo:.2} .. {hi:.2})");
        let (med, lo, hi) = time(runs, || groom::bake(loaded.clone()).unwrap());
        println!("full bake    {count:>7} guides (load mesh + map too):  {med:8.2}  ({lo:.2} .. {hi:.2})");
        let scene = groom::bake(loaded.clone()).unwrap();
        let (med, lo, hi) = time(runs, || groom::baked::encode(&groom::to_baked(&scene)));
        println!("encode       {count:>7} guides:                        {med:8.2}  ({lo:.2} .. {hi:.2})");
    }
    // Styling: 10,000 guides x 16 control points, every bake stage on (length, comb, gravity, collision), against the
    // same guides unstyled (placement and growth only) in the same run.
    let styled = [
        "guides.count=10000",
        "guides.control_points=16",
        "length.keep=0.9",
        "length.variation=0.3",
        "comb.strength=0.6",
        "gravity.strength=12",
        "collision.enabled=true",
    ];
    let loaded = load::load_default(&styled.map(String::from)).unwrap();
    let plain = groom::bake_guides(&loaded.groom, &mesh, map.as_ref(), "bench").unwrap();
    let (med, lo, hi) = time(runs, || {
        let mut g = plain.clone();
        groom::style::style(&loaded.groom, &mut g, &mesh)
    });
    println!("style         10000 guides x 16 (length, comb, gravity, collision): {med:8.2}  ({lo:.2} .. {hi:.2})");
    for (stage, sets) in [
        ("gravity", &["gravity.strength=12"][..]),
        ("collision", &["gravity.strength=12", "collision.enabled=true"][..]),
    ] {
        let mut o: Vec<String> = vec!["guides.count=10000".into(), "guides.control_points=16".into()];
        o.extend(sets.iter().map(|s| s.to_string()));
        let l = load::load_default(&o).unwrap();
        let (med, lo, hi) = time(runs, || {
            let mut g = plain.clone();
            groom::style::style(&l.groom, &mut g, &mesh)
        });
        println!("style         10000 guides x 16, {stage:<10} (and before):       {med:8.2}  ({lo:.2} .. {hi:.2})");
    }
    let (med, lo, hi) = time(runs, || {
        let input = groom::open(None, &[]).unwrap();
        groom::load_mesh(input.groom()).unwrap();
        groom::load_hair_map(input.groom()).unwrap();
    });
    println!("check default groom (parse, validate, load mesh + map): {med:8.2}  ({lo:.2} .. {hi:.2})");
}
