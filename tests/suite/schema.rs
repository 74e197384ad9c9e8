//! The schema: defaults, round trips, the field table, presets and the shipped grooms.

use comb::groom::load::{self, Origin};
use comb::groom::schema::{self, Groom, HairType};

#[test]
fn defaults_are_within_their_ranges() {
    let g = Groom::default();
    load::validate(&g, &|p| p.to_string()).expect("the defaults validate");
    for f in schema::fields() {
        if let (Some(get), Some((lo, hi))) = (f.get, f.range) {
            for v in get(&g) {
                assert!(v >= lo && v <= hi, "{} default {v} outside {lo}..={hi}", f.path);
            }
        }
    }
}

#[test]
fn pretty_ron_round_trips() {
    let mut g = Groom::default();
    g.strands.radius = 0.0025;
    g.shading.model = schema::ShadingModel::Physical;
    g.scalp.hair_map = None;
    let text = load::to_ron(&g);
    assert_eq!(load::parse(&text, "roundtrip").unwrap(), g, "text was:\n{text}");
}

#[test]
fn hairball_is_the_seed_default_and_the_embedded_groom() {
    let file = load::load_file(&super::groom_path("hairball.ron"), &[]).unwrap();
    let embedded = load::load_default(&[]).unwrap();
    assert_eq!(embedded.origin, Origin::Embedded);
    assert_eq!(file.groom, embedded.groom);
    let d = Groom::default();
    // The file writes colours to 4 decimals; everything else is exactly the schema default.
    let mut g = file.groom.clone();
    for (a, b) in g.strands.color.iter().zip(d.strands.color) {
        assert!((a - b).abs() < 1e-4);
    }
    g.strands.color = d.strands.color;
    assert_eq!(g, d);
}

#[test]
fn hair_type_files_apply_their_presets() {
    for (name, t) in [
        ("normal", HairType::Normal),
        ("curly", HairType::Curly),
        ("long", HairType::Long),
        ("long_curly", HairType::LongCurly),
    ] {
        let g = load::load_file(&super::groom_path(&format!("{name}.ron")), &[])
            .unwrap()
            .groom;
        // Every setting of the type, applied to the defaults, gives the file's groom.
        let sets: Vec<String> = t.settings().iter().map(|(p, v)| format!("{p}={v}")).collect();
        let mut expected = load::parse("(version: 1)", "t").unwrap();
        for o in &sets {
            load::apply_override(&mut expected, o).unwrap();
        }
        expected.hair_type = Some(t);
        assert_eq!(g, expected, "{name}");
        assert!(
            t.settings().iter().any(|(p, _)| p.starts_with("gravity.")),
            "{name}: every hair type styles its hair"
        );
    }
}

#[test]
fn file_values_win_over_the_preset() {
    let g = load::parse("(version: 1, hair_type: long, strands: (max_length: 0.7))", "t").unwrap();
    assert_eq!(g.strands.max_length, 0.7);
    assert_eq!(g.strands.noise_amplitude, 0.1);
}

#[test]
fn the_table_covers_every_serialised_field() {
    let tree = serde_json::to_value(Groom::default()).unwrap();
    let mut leaves = Vec::new();
    for (section, body) in tree.as_object().unwrap() {
        match body.as_object() {
            Some(fields) => leaves.extend(fields.keys().map(|k| format!("{section}.{k}"))),
            None => leaves.push(section.clone()),
        }
    }
    for leaf in leaves.iter().filter(|l| *l != "version") {
        assert!(
            schema::field(leaf).is_some(),
            "{leaf} is serialised but not in the field table"
        );
    }
    for f in schema::fields()
        .iter()
        .filter(|f| f.path != "hair_type" && f.path != "preset")
    {
        assert!(
            leaves.iter().any(|l| l == f.path),
            "{} is in the table but not serialised",
            f.path
        );
    }
}

#[test]
fn schema_json_lists_ranges_units_and_docs() {
    let rows: Vec<serde_json::Value> = serde_json::from_str(&comb::cli::schema_json()).unwrap();
    assert_eq!(rows.len(), schema::fields().len());
    let radius = rows.iter().find(|r| r["path"] == "strands.radius").unwrap();
    assert_eq!(radius["min"], 0.0);
    assert_eq!(radius["max"], 0.1);
    assert_eq!(radius["unit"], "scene units");
    assert_eq!(radius["default"], "0.001");
    for r in &rows {
        assert!(
            !r["description"].as_str().unwrap().is_empty(),
            "{} has no description",
            r["path"]
        );
        assert!(r["type"].is_string());
    }
    let seed_table = [
        ("strands.per_guide", 0.0, 64.0),
        ("strands.vertices", 2.0, 64.0),
        ("strands.max_length", 0.01, 2.0),
        ("shading.beta_r", 0.0, 30.0),
        ("shading.alpha_r", 5.0, 10.0),
        ("shadows.intensity", 0.0, 50.0),
    ];
    for (path, lo, hi) in seed_table {
        let r = rows.iter().find(|r| r["path"] == path).unwrap();
        assert_eq!(
            (r["min"].as_f64().unwrap(), r["max"].as_f64().unwrap()),
            (lo, hi),
            "{path}"
        );
    }
}

#[test]
fn overrides_use_schema_paths() {
    let mut g = Groom::default();
    load::apply_override(&mut g, "strands.radius=0.002").unwrap();
    load::apply_override(&mut g, "light.position=(1, 2, 3)").unwrap();
    load::apply_override(&mut g, "shading.model=kajiya_kay").unwrap();
    load::apply_override(&mut g, "shadows.enabled=false").unwrap();
    load::apply_override(&mut g, "scalp.hair_map=None").unwrap();
    load::apply_override(&mut g, "outputs.layers=beauty,alpha").unwrap();
    assert_eq!(g.strands.radius, 0.002);
    assert_eq!(g.light.position, [1.0, 2.0, 3.0]);
    assert_eq!(g.shading.model, schema::ShadingModel::KajiyaKay);
    assert!(!g.shadows.enabled);
    assert_eq!(g.scalp.hair_map, None);
    assert_eq!(g.outputs.layers, vec!["beauty", "alpha"]);
}

/// The value at a dotted path of the groom, as JSON.
fn json_at(g: &Groom, path: &str) -> serde_json::Value {
    let tree = serde_json::to_value(g).unwrap();
    path.split('.').fold(tree, |v, key| v[key].clone())
}

#[test]
fn option_fields_take_none_and_some_as_the_schema_prints_them() {
    let options: Vec<_> = schema::fields()
        .iter()
        .filter(|f| f.ty.starts_with("Option<"))
        .collect();
    assert!(options.len() >= 5, "{}", options.len());
    for spec in options {
        let path = spec.path;
        // The default exactly as `comb schema` prints it gives back the default.
        let mut g = Groom::default();
        load::apply_override(&mut g, &format!("{path}={}", spec.default)).unwrap_or_else(|e| panic!("{path}: {e}"));
        assert_eq!(
            json_at(&g, path),
            json_at(&Groom::default(), path),
            "{path}={}",
            spec.default
        );
        // A value, quoted or not, inside Some or bare.
        let value = spec.choices.first().copied().unwrap_or("some dir/None.png");
        for written in [
            format!("Some(\"{value}\")"),
            format!("Some( {value} )"),
            format!("\"{value}\""),
            value.to_string(),
        ] {
            let mut g = Groom::default();
            load::apply_override(&mut g, &format!("{path}={written}")).unwrap_or_else(|e| panic!("{path}: {e}"));
            assert_eq!(json_at(&g, path), serde_json::json!(value), "{path}={written}");
        }
        // None in either case, and nothing, clear it.
        for written in ["None", "none", ""] {
            let mut g = Groom::default();
            load::apply_override(&mut g, &format!("{path}=Some(\"{value}\")")).unwrap();
            load::apply_override(&mut g, &format!("{path}={written}")).unwrap();
            assert_eq!(json_at(&g, path), serde_json::Value::Null, "{path}={written}");
        }
        // Malformed Some, and (for choices) a value outside them: the override error quotes what was typed.
        let mut bad = vec!["Some(\"x\"".to_string(), "Some()".to_string(), "Some(\"x)".to_string()];
        if !spec.choices.is_empty() {
            bad.push("Some(wavy)".into());
        }
        for written in bad {
            let arg = format!("{path}={written}");
            let e = load::apply_override(&mut Groom::default(), &arg)
                .unwrap_err()
                .to_string();
            assert!(e.contains(&arg) && e.contains(path), "{arg}: {e}");
        }
    }
}

#[test]
fn old_spellings_read_with_a_warning_naming_the_new_one() {
    let dir = tempfile::tempdir().unwrap();
    let body = "    transparency: (method: reference, reference_budget: 8),\n    shadows: (method: reference),\n    outputs: (width: 32, height: 18, layers: [\"beauty\", \"reference\"]),";
    let path = super::write(dir.path(), "old.ron", &super::groom_text(body));
    let o = super::comb(&["check", path.to_str().unwrap()]);
    let err = super::stderr(&o);
    assert!(o.status.success(), "{err}");
    let file = path.display().to_string();
    for line in [
        format!("warning: {file}:4:20: transparency.method `reference` is now called `exact`"),
        format!("warning: {file}:4:39: `transparency.reference_budget` is now called `transparency.exact_budget`"),
        format!("warning: {file}:5:15: shadows.method `reference` is now called `many_layers`"),
        "outputs.layers `reference` is now called `exact`".to_string(),
    ] {
        assert!(err.contains(&line), "missing {line:?} in:\n{err}");
    }
    let g = load::load_file(&path, &[]).unwrap().groom;
    assert_eq!(g.transparency.method, schema::TransparencyMethod::Exact);
    assert_eq!(g.transparency.exact_budget, 8);
    assert_eq!(g.shadows.method, schema::ShadowMethod::ManyLayers);
    // The same through --set, named as the override.
    let o = super::comb(&[
        "check",
        "--set",
        "transparency.method=reference",
        "--set",
        "transparency.reference_budget=4",
    ]);
    let err = super::stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains(
            "warning: --set transparency.method=reference: transparency.method `reference` is now called `exact`"
        ),
        "{err}"
    );
    assert!(
        err.contains("`transparency.reference_budget` is now called `transparency.exact_budget`"),
        "{err}"
    );
    // The new names warn about nothing.
    let o = super::comb(&[
        "check",
        "--set",
        "transparency.method=exact",
        "--set",
        "shadows.method=many_layers",
    ]);
    assert!(
        o.status.success() && !super::stderr(&o).contains("warning"),
        "{}",
        super::stderr(&o)
    );
}
