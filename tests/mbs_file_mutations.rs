//! Hostile mechanism files: random mutations of every file in `mechanisms/` (keys removed and
//! added, values of the wrong type, NaN and negative masses, singular inertias, joints to
//! unknown bodies, names duplicated, joints removed or doubled, the file cut or enlarged
//! a thousandfold) load and build into an engine system or fail with an error that names the
//! line or the key path (or, for a mechanism that cannot be assembled or brought to rest, the
//! solver's reason) — never a panic.
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use serde_json::Value;
use suspension_fmu::mbs::file::{FileError, MechanismFile};

fn mechanisms() -> Vec<(String, String)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("mechanisms");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect()
}

/// One edit of the JSON tree, at the node reached by `at` (indices into object members and
/// array items, taken modulo their number).
#[derive(Clone, Debug)]
enum Edit {
    Remove,
    AddKey,
    /// Replace the value: 0 string, 1 number, 2 array, 3 null, 4 object, 5 bool.
    Retype(u8),
    /// A number replaced: 0 negative, 1 zero, 2 1e308, 3 "NaN" as a string, 4 1e-320.
    Number(u8),
    /// A string replaced by the name of nothing.
    Dangling,
    /// An array item duplicated.
    Duplicate,
}

fn edit() -> impl Strategy<Value = (Vec<usize>, Edit)> {
    let kind = prop_oneof![
        Just(Edit::Remove),
        Just(Edit::AddKey),
        (0u8..6).prop_map(Edit::Retype),
        (0u8..5).prop_map(Edit::Number),
        Just(Edit::Dangling),
        Just(Edit::Duplicate),
    ];
    (prop::collection::vec(any::<usize>(), 1..6), kind)
}

fn apply(value: &mut Value, path: &[usize], edit: &Edit) {
    let Some((&first, rest)) = path.split_first() else {
        return;
    };
    let done = rest.is_empty();
    match value {
        Value::Object(map) if !map.is_empty() => {
            let key = map.keys().nth(first % map.len()).unwrap().clone();
            if done {
                match edit {
                    Edit::Remove => {
                        map.remove(&key);
                    }
                    Edit::AddKey => {
                        map.insert(format!("unexpected_{first}"), Value::from(1.0));
                    }
                    _ => replace(map.get_mut(&key).unwrap(), edit),
                }
            } else {
                apply(map.get_mut(&key).unwrap(), rest, edit);
            }
        }
        Value::Array(items) if !items.is_empty() => {
            let i = first % items.len();
            if done {
                match edit {
                    Edit::Remove => {
                        items.remove(i);
                    }
                    Edit::Duplicate => {
                        let copy = items[i].clone();
                        items.insert(i, copy);
                    }
                    _ => replace(&mut items[i], edit),
                }
            } else {
                apply(&mut items[i], rest, edit);
            }
        }
        other => replace(other, edit),
    }
}

fn replace(value: &mut Value, edit: &Edit) {
    *value = match edit {
        Edit::Retype(k) => match k {
            0 => Value::from("text"),
            1 => Value::from(3.5),
            2 => Value::from(vec![1.0, 2.0]),
            3 => Value::Null,
            4 => serde_json::json!({"x": 1}),
            _ => Value::from(true),
        },
        Edit::Number(k) => match (k, value.as_f64()) {
            (0, Some(x)) => Value::from(-x.abs() - 1.0),
            (1, _) => Value::from(0.0),
            (2, _) => Value::from(1e308),
            (3, _) => Value::from("NaN"),
            _ => Value::from(1e-320),
        },
        Edit::Dangling => Value::from("no_such_thing"),
        Edit::Remove | Edit::AddKey | Edit::Duplicate => Value::Null,
    };
}

/// Loads and builds `text`; Err names what the error failed to name.
fn check(text: &str) -> Result<(), String> {
    let outcome = std::panic::catch_unwind(|| {
        MechanismFile::from_json(text).and_then(|file| {
            file.build_system_with(&suspension_fmu::vehicle::extensions())
                .map(|_| ())
        })
    });
    match outcome {
        Err(payload) => Err(format!(
            "panic: {}",
            payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default()
        )),
        Ok(Ok(())) => Ok(()),
        Ok(Err(FileError::Parse { line, message, .. })) if line > 0 && !message.is_empty() => {
            Ok(())
        }
        Ok(Err(FileError::Invalid { path, message }))
            if !path.is_empty() && !message.is_empty() =>
        {
            Ok(())
        }
        Ok(Err(FileError::Model(e))) if !e.to_string().is_empty() => Ok(()),
        Ok(Err(e)) => Err(format!("an error that names nothing: {e:?}")),
    }
}

#[test]
fn mutated_mechanism_files_give_named_errors_never_panics() {
    let cases = std::env::var("MECHANISM_MUTATIONS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(40u32);
    for (name, text) in mechanisms() {
        let original: Value = serde_json::from_str(&text).unwrap();
        let mut runner = TestRunner::new_with_rng(
            Config {
                cases,
                failure_persistence: None,
                ..Config::default()
            },
            TestRng::from_seed(RngAlgorithm::ChaCha, &[3; 32]),
        );
        let result = runner.run(&prop::collection::vec(edit(), 1..4), |edits| {
            let mut value = original.clone();
            for (path, e) in &edits {
                apply(&mut value, path, e);
            }
            let mutated = serde_json::to_string_pretty(&value).unwrap();
            check(&mutated).map_err(TestCaseError::fail)
        });
        if let Err(e) = result {
            panic!("{name}: {e}");
        }
    }
}

#[test]
fn cut_and_enlarged_files_give_named_errors_never_panics() {
    for (name, text) in mechanisms() {
        for k in 1..40 {
            let cut = &text[..text.len() * k / 40];
            let cut = &cut[..cut.char_indices().last().map_or(0, |(i, _)| i)];
            check(cut).unwrap_or_else(|e| panic!("{name} cut at {}: {e}", cut.len()));
        }
        // A thousand copies of the first body (duplicate names) and a huge description.
        let mut value: Value = serde_json::from_str(&text).unwrap();
        let body = value["bodies"][0].clone();
        let bodies = value["bodies"].as_array_mut().unwrap();
        bodies.extend(std::iter::repeat_n(body, 1000));
        value["description"] = Value::from("x".repeat(10_000_000));
        check(&value.to_string()).unwrap_or_else(|e| panic!("{name} enlarged: {e}"));
    }
}
