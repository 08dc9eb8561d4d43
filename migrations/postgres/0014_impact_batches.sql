-- Issue 29: a batch's impacts as one row instead of a row per rocket (store/impacts.rs), since at
-- 100 worker machines the impact rows were the database's load (the README's sizing). A row holds
-- samples [first_sample, end_sample) of an evaluation: `impacts` is their range, drift and time in
-- sample order, little-endian 8-byte floats, 24 bytes a sample, exactly as flown.
CREATE TABLE impact_batches (
    evaluation_id BIGINT NOT NULL REFERENCES evaluations (id),
    first_sample  BIGINT NOT NULL,
    end_sample    BIGINT NOT NULL,
    impacts       BYTEA NOT NULL,
    PRIMARY KEY (evaluation_id, first_sample),
    CHECK (end_sample > first_sample AND octet_length(impacts) = 24 * (end_sample - first_sample))
);
-- Flown floats barely compress, so a blob is never compressed (which would cost each commit the
-- try): in the row while small (50 impacts are 1.2 kB), out of line (TOAST) when large.
ALTER TABLE impact_batches ALTER COLUMN impacts SET STORAGE EXTERNAL;

-- The rows of before stay in `impacts` until the store moves them, as on SQLite (where SQL cannot
-- write a float's bytes): `serve` and `tolplan migrate` move them after this migration, a part per
-- transaction (store/impacts.rs, move_legacy_impacts), and a worker refuses a database that still
-- holds some. Nothing writes a row there any more: a process of before that commits one (a worker
-- not yet upgraded) is refused, and its batch goes to an upgraded worker when its lease runs out.
CREATE FUNCTION impacts_are_batches() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
    RAISE EXCEPTION 'impacts are stored a batch per row since migration 14 (impact_batches): upgrade this tolplan';
END
$$;
CREATE TRIGGER impacts_are_batches BEFORE INSERT ON impacts FOR EACH STATEMENT EXECUTE FUNCTION impacts_are_batches();
