//! The SI units the FMUs use, with their base-unit exponents, and the one writer of their
//! definitions (modelDescription.xml's `<UnitDefinitions>`, the SSD's `<ssd:Units>`).

use quick_xml::Writer;
use std::io;

/// Exponents of the SI base units (kg, m, s) of a unit; all others are zero here.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BaseUnit {
    pub kg: i8,
    pub m: i8,
    pub s: i8,
}

const fn base(kg: i8, m: i8, s: i8) -> BaseUnit {
    BaseUnit { kg, m, s }
}

/// The definition of a unit by name, `None` for a unit this project does not know.
pub fn unit_definition(name: &str) -> Option<BaseUnit> {
    Some(match name {
        "m" => base(0, 1, 0),
        "m/s" => base(0, 1, -1),
        "m/s2" => base(0, 1, -2),
        "s" => base(0, 0, 1),
        "1/s" => base(0, 0, -1),
        "1/s2" => base(0, 0, -2),
        "1/kg" => base(-1, 0, 0),
        "1/m2" => base(0, -2, 0),
        "kg" => base(1, 0, 0),
        "N" => base(1, 1, -2),
        "N/m" => base(1, 0, -2),
        "N.s/m" => base(1, 0, -1),
        "m/s3" => base(0, 1, -3),
        "1/(kg.s)" => base(-1, 0, -1),
        "kg/s" => base(1, 0, -1),
        "N/s" => base(1, 1, -3),
        "1" => base(0, 0, 0),
        _ => return None,
    })
}

/// The element names of a list of unit definitions: FMI 2.0 and SSP 1.0 write the same content
/// under different names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct UnitElements {
    pub list: &'static str,
    pub unit: &'static str,
    pub base_unit: &'static str,
}

impl UnitElements {
    /// modelDescription.xml's `<UnitDefinitions><Unit><BaseUnit/>`.
    pub const FMI2: UnitElements = UnitElements {
        list: "UnitDefinitions",
        unit: "Unit",
        base_unit: "BaseUnit",
    };
}

/// Writes `units` in this order as a list of definitions by their SI base-unit exponents (zero
/// exponents left out); a unit without a [`unit_definition`] is an `InvalidData` error.
pub fn write_unit_definitions<W: io::Write>(
    w: &mut Writer<W>,
    elements: UnitElements,
    units: &[&str],
) -> io::Result<()> {
    w.create_element(elements.list).write_inner_content(|w| {
        for &u in units {
            let base = unit_definition(u).ok_or_else(|| {
                io::Error::new(io::ErrorKind::InvalidData, format!("unknown unit '{u}'"))
            })?;
            w.create_element(elements.unit)
                .with_attribute(("name", u))
                .write_inner_content(|w| {
                    let mut el = w.create_element(elements.base_unit);
                    for (name, exp) in [("kg", base.kg), ("m", base.m), ("s", base.s)] {
                        if exp != 0 {
                            el = el.with_attribute((name, exp.to_string().as_str()));
                        }
                    }
                    el.write_empty()?;
                    Ok(())
                })?;
        }
        Ok(())
    })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn written(elements: UnitElements, units: &[&str]) -> io::Result<String> {
        let mut w = Writer::new(Vec::new());
        write_unit_definitions(&mut w, elements, units)?;
        Ok(String::from_utf8(w.into_inner()).unwrap())
    }

    #[test]
    fn units_are_written_by_their_nonzero_exponents_under_the_given_names() {
        let ssp = UnitElements {
            list: "ssd:Units",
            unit: "ssc:Unit",
            base_unit: "ssc:BaseUnit",
        };
        assert_eq!(
            written(ssp, &["N", "1"]).unwrap(),
            r#"<ssd:Units><ssc:Unit name="N"><ssc:BaseUnit kg="1" m="1" s="-2"/></ssc:Unit><ssc:Unit name="1"><ssc:BaseUnit/></ssc:Unit></ssd:Units>"#
        );
        let e = written(UnitElements::FMI2, &["furlong"]).unwrap_err();
        assert!(e.to_string().contains("unknown unit 'furlong'"), "{e}");
    }
}
