"""Initial schema: blobs, history nodes and their parameters, objects, collections.

Revision ID: 0001
Revises:
Create Date: 2026-12-12
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0001"
down_revision = None
branch_labels = None
depends_on = None

_IMMUTABLE = ("blobs", "blob_chunks", "node_params", "nodes", "node_parents", "node_arrays",
              "collections", "objects", "object_arrays", "collection_members", "collection_keywords")


def upgrade() -> None:
    op.create_table('blobs',
    sa.Column('sha256', sa.String(length=64), nullable=False),
    sa.Column('dtype', sa.String(length=8), nullable=False),
    sa.Column('shape', sa.Text(), nullable=False),
    sa.Column('nbytes', sa.BigInteger(), nullable=False),
    sa.Column('nchunks', sa.Integer(), nullable=False),
    sa.PrimaryKeyConstraint('sha256')
    )
    op.create_table('collections',
    sa.Column('id', sa.Integer(), autoincrement=True, nullable=False),
    sa.Column('submitted', sa.DateTime(), nullable=False),
    sa.Column('submitter', sa.String(length=200), nullable=False),
    sa.Column('db_user', sa.String(length=200), nullable=True),
    sa.Column('host', sa.String(length=255), nullable=False),
    sa.Column('os', sa.String(length=255), nullable=False),
    sa.Column('package_version', sa.String(length=64), nullable=False),
    sa.Column('experiment_title', sa.Text(), nullable=False),
    sa.Column('experiment_description', sa.Text(), nullable=False),
    sa.Column('analysis_description', sa.Text(), nullable=False),
    sa.Column('quantity', sa.Text(), nullable=True),
    sa.Column('reference_ids', sa.Text(), nullable=False),
    sa.Column('additional_authors', sa.Text(), nullable=True),
    sa.Column('additional_comments', sa.Text(), nullable=True),
    sa.Column('search', sa.Text(), nullable=False),
    sa.PrimaryKeyConstraint('id')
    )
    op.create_index(op.f('ix_collections_submitted'), 'collections', ['submitted'], unique=False)
    op.create_index(op.f('ix_collections_submitter'), 'collections', ['submitter'], unique=False)
    op.create_table('node_params',
    sa.Column('sha256', sa.String(length=64), nullable=False),
    sa.Column('params', sa.Text(), nullable=False),
    sa.PrimaryKeyConstraint('sha256')
    )
    op.create_table('blob_chunks',
    sa.Column('sha256', sa.String(length=64), nullable=False),
    sa.Column('seq', sa.Integer(), autoincrement=False, nullable=False),
    sa.Column('data', sa.LargeBinary(), nullable=False),
    sa.ForeignKeyConstraint(['sha256'], ['blobs.sha256'], ),
    sa.PrimaryKeyConstraint('sha256', 'seq')
    )
    op.create_table('collection_keywords',
    sa.Column('collection_id', sa.Integer(), nullable=False),
    sa.Column('keyword', sa.String(length=200), nullable=False),
    sa.ForeignKeyConstraint(['collection_id'], ['collections.id'], ),
    sa.PrimaryKeyConstraint('collection_id', 'keyword')
    )
    op.create_index('ix_collection_keywords_keyword', 'collection_keywords', ['keyword'], unique=False)
    op.create_table('nodes',
    sa.Column('id', sa.String(length=64), nullable=False),
    sa.Column('op', sa.String(length=200), nullable=False),
    sa.Column('version', sa.Integer(), nullable=False),
    sa.Column('params_sha256', sa.String(length=64), nullable=False),
    sa.Column('output', sa.Text(), nullable=False),
    sa.Column('package_version', sa.String(length=64), nullable=False),
    sa.Column('time', sa.String(length=64), nullable=False),
    sa.ForeignKeyConstraint(['params_sha256'], ['node_params.sha256'], ),
    sa.PrimaryKeyConstraint('id')
    )
    op.create_index(op.f('ix_nodes_op'), 'nodes', ['op'], unique=False)
    op.create_table('node_arrays',
    sa.Column('node_id', sa.String(length=64), nullable=False),
    sa.Column('sha256', sa.String(length=64), nullable=False),
    sa.ForeignKeyConstraint(['node_id'], ['nodes.id'], ),
    sa.ForeignKeyConstraint(['sha256'], ['blobs.sha256'], ),
    sa.PrimaryKeyConstraint('node_id', 'sha256')
    )
    op.create_table('node_parents',
    sa.Column('node_id', sa.String(length=64), nullable=False),
    sa.Column('position', sa.Integer(), autoincrement=False, nullable=False),
    sa.Column('parent_id', sa.String(length=64), nullable=False),
    sa.ForeignKeyConstraint(['node_id'], ['nodes.id'], ),
    sa.ForeignKeyConstraint(['parent_id'], ['nodes.id'], ),
    sa.PrimaryKeyConstraint('node_id', 'position')
    )
    op.create_index('ix_node_parents_parent', 'node_parents', ['parent_id'], unique=False)
    op.create_table('objects',
    sa.Column('id', sa.Integer(), autoincrement=True, nullable=False),
    sa.Column('uuid', sa.String(length=64), nullable=False),
    sa.Column('content_sha256', sa.String(length=64), nullable=False),
    sa.Column('type', sa.String(length=100), nullable=False),
    sa.Column('name', sa.Text(), nullable=False),
    sa.Column('description', sa.Text(), nullable=False),
    sa.Column('yunits', sa.String(length=200), nullable=True),
    sa.Column('xunits', sa.String(length=200), nullable=True),
    sa.Column('nsamples', sa.BigInteger(), nullable=True),
    sa.Column('fs', sa.Float(), nullable=True),
    sa.Column('t0', sa.String(length=40), nullable=True),
    sa.Column('nsecs', sa.Float(), nullable=True),
    sa.Column('t_start', sa.Float(), nullable=True),
    sa.Column('t_end', sa.Float(), nullable=True),
    sa.Column('fmin', sa.Float(), nullable=True),
    sa.Column('fmax', sa.Float(), nullable=True),
    sa.Column('model_type', sa.String(length=200), nullable=True),
    sa.Column('meta', sa.Text(), nullable=False),
    sa.Column('procinfo', sa.Text(), nullable=False),
    sa.Column('history', sa.String(length=64), nullable=False),
    sa.Column('submitted', sa.DateTime(), nullable=False),
    sa.Column('submitter', sa.String(length=200), nullable=False),
    sa.Column('search', sa.Text(), nullable=False),
    sa.ForeignKeyConstraint(['history'], ['nodes.id'], ),
    sa.PrimaryKeyConstraint('id'),
    sa.UniqueConstraint('uuid')
    )
    op.create_index(op.f('ix_objects_history'), 'objects', ['history'], unique=False)
    op.create_index(op.f('ix_objects_name'), 'objects', ['name'], unique=False)
    op.create_index(op.f('ix_objects_submitted'), 'objects', ['submitted'], unique=False)
    op.create_index(op.f('ix_objects_submitter'), 'objects', ['submitter'], unique=False)
    op.create_index(op.f('ix_objects_t_end'), 'objects', ['t_end'], unique=False)
    op.create_index(op.f('ix_objects_t_start'), 'objects', ['t_start'], unique=False)
    op.create_index(op.f('ix_objects_type'), 'objects', ['type'], unique=False)
    op.create_table('collection_members',
    sa.Column('collection_id', sa.Integer(), nullable=False),
    sa.Column('position', sa.Integer(), autoincrement=False, nullable=False),
    sa.Column('object_id', sa.Integer(), nullable=False),
    sa.ForeignKeyConstraint(['collection_id'], ['collections.id'], ),
    sa.ForeignKeyConstraint(['object_id'], ['objects.id'], ),
    sa.PrimaryKeyConstraint('collection_id', 'position')
    )
    op.create_index(op.f('ix_collection_members_object_id'), 'collection_members', ['object_id'], unique=False)
    op.create_table('object_arrays',
    sa.Column('object_id', sa.Integer(), nullable=False),
    sa.Column('name', sa.String(length=100), nullable=False),
    sa.Column('sha256', sa.String(length=64), nullable=False),
    sa.ForeignKeyConstraint(['object_id'], ['objects.id'], ),
    sa.ForeignKeyConstraint(['sha256'], ['blobs.sha256'], ),
    sa.PrimaryKeyConstraint('object_id', 'name')
    )
    op.create_index(op.f('ix_object_arrays_sha256'), 'object_arrays', ['sha256'], unique=False)
    if op.get_bind().dialect.name == "sqlite":
        # Submitted content is immutable: refuse UPDATE and DELETE at the database level.
        for table in _IMMUTABLE:
            for action in ("UPDATE", "DELETE"):
                op.execute(f"CREATE TRIGGER {table}_no_{action.lower()} BEFORE {action} ON {table} "
                           f"BEGIN SELECT RAISE(ABORT, 'pyltpda repository content is immutable: "
                           f"{action} on {table} refused'); END")


def downgrade() -> None:
    if op.get_bind().dialect.name == "sqlite":
        for table in _IMMUTABLE:
            for action in ("update", "delete"):
                op.execute(f"DROP TRIGGER IF EXISTS {table}_no_{action}")
    for table in ("collection_keywords", "collection_members", "object_arrays", "objects",
                  "collections", "node_arrays", "node_parents", "nodes", "node_params", "blob_chunks",
                  "blobs"):
        op.drop_table(table)
