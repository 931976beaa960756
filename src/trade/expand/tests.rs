use super::*;
use crate::trade::{StudyOutputs, StudyParameter};
use serde_json::json;

fn study(grid: Value) -> StudyRequest {
    StudyRequest {
        base: json!({"spin": {"values_rad_s": [0.0, 5.0]}, "output": {"modes": 2},
                     "model": {"expansion": {"order": 1}, "elements": {"count": 2}}}),
        parameters: vec![
            StudyParameter {
                name: "length_m".into(),
                pointer: "/boom/length_m".into(),
            },
            StudyParameter {
                name: "tip_mass_kg".into(),
                pointer: "/tip_load/mass_kg".into(),
            },
        ],
        grid: Some(serde_json::from_value(grid).unwrap()),
        points: None,
        outputs: StudyOutputs::default(),
    }
}

#[test]
fn grid_is_the_cartesian_product_last_fastest() {
    let s = study(json!([[0.5, 1.0], [0.1, 0.2, 0.3]]));
    let points = expand(&s, &StudyLimits::default()).unwrap();
    assert_eq!(points.len(), 6);
    let v: Vec<(f64, f64)> = points
        .iter()
        .map(|p| (p.values[0].as_f64().unwrap(), p.values[1].as_f64().unwrap()))
        .collect();
    assert_eq!(
        v,
        [
            (0.5, 0.1),
            (0.5, 0.2),
            (0.5, 0.3),
            (1.0, 0.1),
            (1.0, 0.2),
            (1.0, 0.3)
        ]
    );
    assert_eq!(points[4].request.boom.length_m, 1.0);
    // The tip object was created by the pointer.
    assert_eq!(
        points[4].request.tip_load.as_ref().unwrap().mass_kg,
        Some(0.2)
    );
    assert!(points.iter().all(|p| p.work_s > 0.0));
}

#[test]
fn every_bad_point_is_named_with_its_index_and_the_value_that_set_it() {
    // A negative length in the first list: points 0 to 2 (its row) fail, each naming
    // /grid/0/0; a negative mass fails points 1 and 4 at /grid/1/1.
    let s = study(json!([[-1.0, 1.0], [0.1, -0.2, 0.3]]));
    let errors = expand(&s, &StudyLimits::default()).unwrap_err();
    let length: Vec<&FieldError> = errors.iter().filter(|e| e.pointer == "/grid/0/0").collect();
    assert_eq!(length.len(), 3, "{errors:#?}");
    for (i, e) in length.iter().enumerate() {
        assert!(
            e.message.starts_with(&format!("point {i} (length_m=-1.0")),
            "{}",
            e.message
        );
        assert!(e.message.contains("/boom/length_m"), "{}", e.message);
    }
    let mass: Vec<&FieldError> = errors.iter().filter(|e| e.pointer == "/grid/1/1").collect();
    assert_eq!(mass.len(), 2, "{errors:#?}");
    assert!(
        mass[1].message.starts_with("point 4 "),
        "{}",
        mass[1].message
    );
}

#[test]
fn shape_problems_and_limits() {
    let mut s = study(json!([[1.0], [0.1]]));
    s.points = Some(vec![]);
    let e = expand(&s, &StudyLimits::default()).unwrap_err();
    assert_eq!(e[0].pointer, "/");
    let s = study(json!([[0.5, 1.0, 1.5], [0.1, 0.2]]));
    let limits = StudyLimits {
        max_points: 5,
        ..StudyLimits::default()
    };
    let e = expand(&s, &limits).unwrap_err();
    assert_eq!((e[0].pointer.as_str(), e.len()), ("/grid", 1), "{e:?}");
    assert!(e[0].message.contains("6 points: allowed 1..=5"));
    let limits = StudyLimits {
        max_work_s: 1e-6,
        ..StudyLimits::default()
    };
    let e = expand(&s, &limits).unwrap_err();
    assert!(
        e[0].message.contains("together on the reference machine"),
        "{e:?}"
    );
    let mut s = study(json!([[1.0], [0.1]]));
    s.parameters[1].pointer = "/boom".into();
    s.parameters[1].name = "length_m".into();
    let e = expand(&s, &StudyLimits::default()).unwrap_err();
    let at: Vec<&str> = e.iter().map(|e| e.pointer.as_str()).collect();
    assert_eq!(at, ["/parameters/1/name", "/parameters/1/pointer"]);
}

#[test]
fn outputs_must_be_on_the_sweep() {
    let mut s = study(json!([[1.0], [0.1]]));
    s.outputs.frequencies_at_spin_rad_s = vec![5.0, 2.5];
    s.outputs.modes = 3;
    let e = expand(&s, &StudyLimits::default()).unwrap_err();
    let at: Vec<&str> = e.iter().map(|e| e.pointer.as_str()).collect();
    assert_eq!(
        at,
        ["/outputs/modes", "/outputs/frequencies_at_spin_rad_s/1"]
    );
}

#[test]
fn set_pointer_creates_objects_and_escapes() {
    let mut v = json!({"a": {"b": 1}, "l": [1, 2]});
    set_pointer(&mut v, "/a/c~1d/e", json!(2)).unwrap();
    set_pointer(&mut v, "/l/1", json!(3)).unwrap();
    assert_eq!(v, json!({"a": {"b": 1, "c/d": {"e": 2}}, "l": [1, 3]}));
    assert!(set_pointer(&mut v, "/a/b/x", json!(0)).is_err());
    assert!(set_pointer(&mut v, "/l/5", json!(0)).is_err());
    assert!(set_pointer(&mut v, "/x~2", json!(0)).is_err());
}
