"""Presets, their tags and their versions.

Revision ID: 0001_presets
Revises:
Create Date: 2026-12-14
"""

import sqlalchemy as sa
from alembic import op


revision = "0001_presets"
down_revision = None
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table(
        "presets",
        sa.Column("id", sa.String(40), nullable=False),
        sa.Column("name", sa.Text(), nullable=False),
        sa.Column("name_folded", sa.Text(), nullable=False),
        sa.Column("description", sa.Text(), nullable=False),
        sa.Column("author", sa.Text(), nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("updated_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("current_version", sa.Integer(), nullable=False),
        sa.PrimaryKeyConstraint("id", name="pk_presets"),
    )
    op.create_index("ix_presets_updated_at", "presets", ["updated_at"])
    op.create_index("ix_presets_created_at", "presets", ["created_at"])
    op.create_table(
        "preset_tags",
        sa.Column("preset_id", sa.String(40), nullable=False),
        sa.Column("tag", sa.String(64), nullable=False),
        sa.ForeignKeyConstraint(
            ["preset_id"], ["presets.id"], name="fk_preset_tags_preset_id_presets", ondelete="CASCADE"
        ),
        sa.PrimaryKeyConstraint("preset_id", "tag", name="pk_preset_tags"),
    )
    op.create_index("ix_preset_tags_tag", "preset_tags", ["tag"])
    op.create_table(
        "preset_versions",
        sa.Column("preset_id", sa.String(40), nullable=False),
        sa.Column("version", sa.Integer(), nullable=False),
        sa.Column("schema_version", sa.Integer(), nullable=False),
        sa.Column("scene", sa.Text(), nullable=False),
        sa.Column("thumbnail", sa.LargeBinary(), nullable=True),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.ForeignKeyConstraint(
            ["preset_id"], ["presets.id"], name="fk_preset_versions_preset_id_presets", ondelete="CASCADE"
        ),
        sa.PrimaryKeyConstraint("preset_id", "version", name="pk_preset_versions"),
    )


def downgrade() -> None:
    op.drop_table("preset_versions")
    op.drop_index("ix_preset_tags_tag", table_name="preset_tags")
    op.drop_table("preset_tags")
    op.drop_index("ix_presets_created_at", table_name="presets")
    op.drop_index("ix_presets_updated_at", table_name="presets")
    op.drop_table("presets")
